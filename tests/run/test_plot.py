"""A run's learning-curve PNG (``primacy.run.plot``): drawn from ``metrics.csv`` without pyplot's global state."""

import numpy as np
from PIL import Image

from primacy.run.plot import plot_learning_curve


def _metrics(path, rows):
    path.write_text("env_step,eval_return,eval_return_std,reset_events\n"
                    + "".join(f"{s},{r},{sd},{e}\n" for s, r, sd, e in rows))


def test_curve_is_a_png_of_the_set_size_with_the_resets_drawn(tmp_path):
    plain, reset = tmp_path / "plain", tmp_path / "reset"
    for d in (plain, reset):
        d.mkdir()
    rows = [(500, 10.0, 1.0, ""), (1000, 200.0, 5.0, ""), (1500, 900.0, 20.0, "")]
    _metrics(plain / "metrics.csv", rows)
    _metrics(reset / "metrics.csv", [*rows[:1], (1000, 200.0, 5.0, "model"), rows[2]])
    images = [np.asarray(Image.open(plot_learning_curve(d)).convert("RGB")) for d in (plain, reset)]
    assert all(im.shape == (432, 720, 3) for im in images)  # 6 x 3.6 inches at 120 dpi
    red = [((im[..., 0] > 180) & (im[..., 1] < 120) & (im[..., 2] < 120)).sum() for im in images]
    assert red[0] == 0 and red[1] > 100, red  # the reset's dashed red line (C3), only where a reset happened


def test_the_curve_draws_the_score_its_algorithm_declares(tmp_path):
    """A run of the world model alone logs no return: the registry's probe score (its error on the next
    window, log scale) is what its curve draws, and the return's curve of the same file is empty."""
    from primacy.api import program
    from primacy.run.score import RETURN

    (tmp_path / "metrics.csv").write_text("env_step,model_mse_new,reset_events\n100,0.5,\n200,0.05,model\n300,0.01,\n")
    probe = program("probe").score
    assert probe.column == "model_mse_new" and not probe.higher_is_better and probe.log_scale

    def blue(score):
        im = np.asarray(Image.open(plot_learning_curve(tmp_path, score, tmp_path / "c.png")).convert("RGB"))
        return ((im[..., 2] > 150) & (im[..., 0] < 80) & (im[..., 1] < 160)).sum()  # C0, the score's line

    assert blue(probe) > 5 * blue(RETURN)  # an empty plot has only its legend's swatches
    assert program("sac").score == program("mbpo").score == RETURN
    assert program("autombpo").score.column == "stage_score"
