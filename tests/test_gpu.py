"""The loop on CUDA (skipped without a GPU), and a clear error when CUDA is asked for but absent."""

import pytest
import torch

from primacy.cli import main
from primacy.config import build_config
from primacy.mbpo.loop import MBPORun, train


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_tiny_run_on_cuda(tmp_path):
    cfg = build_config("mbpo", ["overlay=tiny", "device=cuda", "reset.target=model", "reset.interval=300",
                                f"run.dir={tmp_path}", "run.tensorboard=false"])
    run = MBPORun(cfg, tmp_path)
    train(run)
    run.log.close()
    assert run.step == cfg.total_steps and run.reset_count == 2
    assert next(run.model.parameters()).is_cuda and len(run.env_buffer) == cfg.total_steps


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the error without CUDA")
def test_cuda_without_gpu_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "mbpo", "overlay=tiny", "device=cuda", f"run.dir={tmp_path / 'r'}"])
    assert exc.value.code == 2
    assert "no CUDA device" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
