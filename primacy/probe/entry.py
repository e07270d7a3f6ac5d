"""The model-only probe's registry entry and its score (the world model's error, no returns)."""

from primacy.probe.config import ProbeConfig
from primacy.run.algorithm import Algorithm, gym_preset_name
from primacy.run.score import Report, Score

__all__ = ["MODEL_ERROR", "PROBE_ENTRY"]

MODEL_ERROR = Score("model_mse_new", higher_is_better=False, label="model MSE on the next window",
                    x_label="stream transitions", spread="± std over runs", log_scale=True, report=Report.errors,
                    curves=(("model_mse_new", "model MSE on the next window (not trained on)"),
                            ("model_mse_buffer", "model MSE on D_env"),
                            ("model_mse_reserved", "model MSE on the reserved buffer")),
                    secondary=(("model_mmse_new", "sampled MMSE on the next window"),
                               ("model_mse_buffer", "MSE on D_env"),
                               ("model_mmse_buffer", "sampled MMSE on D_env (Fig. 7)"),
                               ("model_mse_reserved", "MSE on the reserved buffer")))
"""The probe's score: the world model's error on the next window of its stream (no agent, no returns)."""

PROBE_ENTRY = Algorithm("probe", "the world model alone on a recorded stream: its primacy bias and the reset's effect, "
                        "no agent", ProbeConfig, "primacy.probe.loop:Probe", "probe", gym_preset_name,
                        "primacy.probe.loop:check_probe", score=MODEL_ERROR, seed_axis=True,
                        utd_axis="model.utd_mult")
