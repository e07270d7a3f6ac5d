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
    run.shell.close()
    assert run.shell.step == run.cfg.total_steps and run.learner.counters.resets == 2
    assert next(run.model.parameters()).is_cuda and len(run.learner.env_buffer) == run.cfg.total_steps


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the error without CUDA")
def test_cuda_without_gpu_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "mbpo", "overlay=tiny", "device=cuda", f"run.dir={tmp_path / 'r'}"])
    assert exc.value.code == 2
    assert "no CUDA device" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
