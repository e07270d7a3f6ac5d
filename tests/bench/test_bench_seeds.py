"""``primacy bench --only seeds``: the seed axis in one process against single-seed processes (a tiny config)."""

from primacy.bench.seeds import bench_seeds, measure, measure_interval, seeds_table

TINY = {"tiny": ("sac", ["env=InvertedPendulum-v5", "overlay=tiny"])}


def test_measure_counts_every_seed_s_env_steps():
    one = measure(1, False, TINY["tiny"][1], "cpu", 0.3, 1)
    two = measure(2, True, TINY["tiny"][1], "cpu", 0.3, 1)
    assert one["env_steps"] >= 1 and one["env_steps_per_s"] > 0
    assert two["env_steps"] % 2 == 0 and two["env_steps"] >= 2  # both seeds step together
    assert two["env_steps_per_s"] == two["env_steps"] / two["seconds"]


def test_bench_seeds_table_has_a_row_per_seed_count():
    results = bench_seeds(2, "cpu", 0.3, counts=(1, 2), configs=TINY)
    rows = results["tiny"]
    assert set(rows) == {1, 2} and rows[2]["threads_each"] == 1 and rows[1]["threads_each"] == 2
    assert all(r["one_process"] > 0 and r["processes"] > 0 for r in rows.values())
    table = seeds_table(results, 2)
    assert "one process" in table and table.count("x   (") == 2


def test_measure_interval_times_one_model_interval_of_mbpo():
    settings = ["env=Hopper-v5", "overlay=tiny"]  # model interval 100 steps
    two = measure_interval(2, True, settings, "cpu", 0.0, 1)
    one = measure_interval(1, False, settings, "cpu", 0.0, 1)
    assert two["env_steps"] == 200 and one["env_steps"] == 100
    assert two["seconds"] > 0 and one["env_steps_per_s"] > 0
