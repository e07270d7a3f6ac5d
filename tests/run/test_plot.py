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
