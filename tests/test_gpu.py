"""The loop on CUDA (skipped without a GPU), and a clear error when CUDA is asked for but absent."""

import pytest
import torch

from primacy.api import open_run
from primacy.cli import main


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_tiny_run_on_cuda(tmp_path):
    run = open_run("mbpo", ["overlay=tiny", "device=cuda", "reset.target=model", "reset.interval=300",
                            f"run.dir={tmp_path}", "run.tensorboard=false"])
    run.train()
    run.shells[0].close()
    assert run.step == run.cfg.total_steps and run.learner.counters[0].resets == 2
    assert next(run.model.parameters()).is_cuda and len(run.learner.env_buffers[0]) == run.cfg.total_steps


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the error without CUDA")
def test_cuda_without_gpu_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "mbpo", "overlay=tiny", "device=cuda", f"run.dir={tmp_path / 'r'}"])
    assert exc.value.code == 2
    assert "no CUDA device" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def _graphed_run(run_dir, target: str, crash_at: int = 0, resume: bool = False):
    from primacy.mbpo.loop import MBPO

    run = open_run("mbpo", ["overlay=tiny", "device=cuda", "cuda_graphs=true", f"reset.target={target}",
                            "reset.interval=300", "total_steps=600", f"run.dir={run_dir}", "run.tensorboard=false"],
                   resume=resume)
    original = MBPO.update_agent

    def update_agent(n):
        if run.step == crash_at:
            raise KeyboardInterrupt("simulated crash")
        return original(run, n)

    run.update_agent = update_agent
    try:
        run.train()
    finally:
        run.shells[0].close()
    return run


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
@pytest.mark.parametrize("target", ["model", "agent"])
def test_cuda_graphs_run_resumes_bit_identically_and_captures(tmp_path, target):
    from primacy.run.logger import read_metrics

    ref = _graphed_run(tmp_path / "ref", target)
    # the agent reset drops Adam state (optimizer="fresh"): its graph records again; a model reset
    # zeroes moments in place, so the model's graph stays
    assert ref.learner.agent._graph.captures == (2 if target == "agent" else 1)
    assert ref.model_learner.graph.captures == 1
    with pytest.raises(KeyboardInterrupt):
        _graphed_run(tmp_path / "run", target, crash_at=450)
    _graphed_run(tmp_path / "run", target, resume=True)
    rows = [[{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(d / "metrics.csv")]
            for d in (tmp_path / "ref", tmp_path / "run")]
    assert rows[0] == rows[1] and len(rows[0]) == 6
