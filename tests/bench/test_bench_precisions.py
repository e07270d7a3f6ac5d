"""``primacy bench`` times bf16 only where the device has fast bf16 matmuls, unless asked."""

import subprocess
import sys

import torch

from primacy.bench import bench_precisions


def test_bf16_is_timed_only_on_fast_bf16_devices_unless_asked(monkeypatch):
    import primacy.bench as bench

    cpu = torch.device("cpu")
    monkeypatch.setattr(bench, "fast_bf16", lambda device_type: False)
    precisions, why = bench_precisions(cpu, None)
    assert precisions == ("fp32",) and "bf16 columns skipped" in why and "\n" not in why
    assert bench_precisions(cpu, ("fp32", "bf16")) == (("fp32", "bf16"), None)
    monkeypatch.setattr(bench, "fast_bf16", lambda device_type: True)
    assert bench_precisions(cpu, None) == (("fp32", "bf16"), None)


def test_a_bad_precision_is_one_line_and_status_2():
    out = subprocess.run([sys.executable, "-m", "primacy", "bench", "--only", "sac", "--precision", "fp16"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [out.stderr.strip()] and "--precision" in out.stderr
