"""The loop benchmark's in-loop quantities add up (timings are measured by `primacy bench`, never asserted)."""

import torch

from primacy.bench.loop import LOOP_ROWS, bench_loop, bench_loop_process, loop_table


def test_loop_benchmark_counts_every_phase_of_two_model_intervals():
    r = bench_loop(torch.device("cpu"), "InvertedPendulum-v5", intervals=2, settings=("overlay=tiny",))
    assert r["steps"] == 200  # two intervals of 100 env steps after the 200-step warm-up
    shares = [r[f"share_{k}"] for k in ("env", "model", "rollout", "agent")]
    assert all(s > 0 for s in shares) and 0.5 < sum(shares) <= 1.0 + 1e-9
    # two trainings of at most 3 epochs each; the first's iterations are timed apart from the second's
    assert r["model_iterations"] > 0 and r["model_first_ms"] > 0 and r["model_later_ms"] > 0
    assert r["first_training_s"] < r["seconds"]
    assert (r["trainings"], r["rollout_events"], r["sac_updates"]) == (2, 2, 200)  # agent.utd 1 in the overlay
    assert abs(r["sac_ms"] * 200 / 1e3 - r["share_agent"] * r["seconds"]) < 1e-9
    assert r["peak_rss_mb"] > 50
    table = loop_table({"fp32": r, "bf16": r})
    assert len(table.splitlines()) == 1 + len(LOOP_ROWS) and "fp32" in table.splitlines()[0]


def test_loop_benchmark_process_runs_the_settings_it_is_given():
    """`primacy bench --only loop overlay=paper_code ...` reaches the loop: tiny settings give 2 x 100 steps."""
    r = bench_loop_process(torch.device("cpu"), "fp32", 1, settings=("overlay=tiny",))
    assert (r["steps"], r["trainings"], r["sac_updates"]) == (200, 2, 200)  # the Hopper preset: 500 steps, 10,000
