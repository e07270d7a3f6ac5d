"""``termination=module:function``: a user's own batched termination function, checked on real
transitions before anything of the run is built; bad ones get one line and exit 2."""

import sys
import textwrap

import pytest
import torch

from primacy.cli import main
from primacy.envs.user_termination import check_termination, load_termination
from primacy.errors import ConfigError

USER_MODULE = '''
import torch

calls = 0


def hopper_done(obs, act, next_obs):
    """Hopper-v5 as a user writes it from gymnasium's docs: unhealthy height, angle or state."""
    global calls
    calls += 1
    z, angle = next_obs[:, 0], next_obs[:, 1]
    healthy = (z > 0.7) & (angle.abs() < 0.2) & (next_obs[:, 1:].abs() < 100).all(-1)
    return ~healthy


def never(obs, act, next_obs):
    return torch.zeros(len(obs), dtype=torch.bool)


def raises(obs, act, next_obs):
    raise RuntimeError("boom")


def wrong_shape(obs, act, next_obs):
    return torch.zeros(len(obs), 1, dtype=torch.bool)


def hopper_done_float(obs, act, next_obs):
    """The same rule returning 0./1. floats, as a user porting a NumPy function may write it."""
    global calls
    calls += 1
    return hopper_done(obs, act, next_obs).float()


def halves(obs, act, next_obs):
    return torch.full((len(obs),), 0.5)


not_a_function = 3
'''


@pytest.fixture
def user_terms(tmp_path, monkeypatch):
    (tmp_path / "user_terms.py").write_text(textwrap.dedent(USER_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("user_terms", None)
    yield __import__("user_terms")
    sys.modules.pop("user_terms", None)


def _exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert exc.value.code == 2 and len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_a_correct_function_passes_the_check_and_counts_real_terminations(user_terms):
    fn = load_termination("user_terms:hopper_done")
    assert check_termination(fn, "user_terms:hopper_done", "Hopper-v5", seed=0) > 20  # random Hopper falls often
    assert check_termination(load_termination("user_terms:never"), "user_terms:never", "Pendulum-v1", 0) == 0


def test_a_function_that_disagrees_with_the_env_is_refused_naming_the_first_disagreement(user_terms):
    with pytest.raises(ConfigError, match=r"termination=user_terms:never: disagrees with Hopper-v5 on \d+ of 2000 "
                                          r"real transitions; the first, #\d+: env terminated=True, function False"):
        check_termination(load_termination("user_terms:never"), "user_terms:never", "Hopper-v5", seed=0)


@pytest.mark.parametrize("spec, needle", [
    ("user_terms:raises", "raised RuntimeError on a batch of 2000 transitions"),
    ("user_terms:wrong_shape", "returned shape (2000, 1) for 2000 transitions"),
    ("user_terms:halves", "returned torch.float32 values other than 0 and 1 (e.g. 0.5)"),
    ("user_terms:missing", "user_terms has no function missing"),
    ("user_terms:not_a_function", "is a int, not a function"),
    ("no_such_module_xyz:fn", "cannot import no_such_module_xyz"),
])
def test_bad_functions_are_one_line_exit_2_and_nothing_is_written(spec, needle, user_terms, tmp_path, capsys):
    run_dir = tmp_path / "run"
    line = _exit_2(["train", "mbpo", "env=Hopper-v5", "overlay=tiny", f"termination={spec}", f"run.dir={run_dir}"],
                   capsys)
    assert needle in line and not run_dir.exists()


def test_bad_syntax_and_disagreement_through_the_cli(user_terms, tmp_path, capsys):
    line = _exit_2(["train", "mbpo", "env=Hopper-v5", "termination=not a function", f"run.dir={tmp_path}/a"], capsys)
    assert "termination must be auto, never, learned or module:function" in line
    line = _exit_2(["train", "mbpo", "env=Hopper-v5", "overlay=tiny", "termination=user_terms:never",
                    f"run.dir={tmp_path}/b"], capsys)
    assert "disagrees with Hopper-v5" in line and not (tmp_path / "b").exists()
    line = _exit_2(["train", "mbpo", "env=Pendulum-v1", f"run.dir={tmp_path}/c"], capsys)
    assert "no termination function for Pendulum-v1" in line and "termination=module:function" in line


def test_hopper_trains_through_the_cli_with_the_users_function_in_its_rollouts(user_terms, tmp_path):
    main(["train", "mbpo", "env=Hopper-v5", "overlay=tiny", "total_steps=300", "termination=user_terms:hopper_done",
          f"run.dir={tmp_path}/run", "run.tensorboard=false"])
    assert (tmp_path / "run" / "done.json").exists()
    assert user_terms.calls > 2  # the check's two calls, then the model rollouts'


def test_pendulum_trains_with_termination_never(tmp_path):
    main(["train", "mbpo", "env=Pendulum-v1", "termination=never", "overlay=tiny", "total_steps=300",
          f"run.dir={tmp_path}/run", "run.tensorboard=false"])
    assert (tmp_path / "run" / "done.json").exists()


def test_a_function_returning_0_and_1_as_floats_is_read_as_booleans_in_the_check_and_the_rollouts(user_terms,
                                                                                               tmp_path):
    fn = load_termination("user_terms:hopper_done_float")
    assert check_termination(fn, "user_terms:hopper_done_float", "Hopper-v5", seed=0) > 20
    out = fn(torch.zeros(3, 11), torch.zeros(3, 3), torch.zeros(3, 11))
    assert out.dtype == torch.bool and out.all()  # height 0: fallen
    main(["train", "mbpo", "env=Hopper-v5", "overlay=tiny", "total_steps=300",
          "termination=user_terms:hopper_done_float", f"run.dir={tmp_path}/run", "run.tensorboard=false"])
    assert (tmp_path / "run" / "done.json").exists()
    assert user_terms.calls > 2
