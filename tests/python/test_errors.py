"""Errors never crash the interpreter: every kind of bad input raises the Python exception the user would catch,
with the CLI's message."""
import pytest

import gridppo


def test_missing_paths_raise_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="no run directory or checkpoint at"):
        gridppo.evaluate(tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="no checkpoint at"):
        gridppo.Policy(tmp_path)  # a directory without checkpoints/latest.safetensors
    with pytest.raises(FileNotFoundError):
        gridppo.load_checkpoint(tmp_path / "nope.safetensors")
    with pytest.raises(FileNotFoundError, match="run directory to resume"):
        gridppo.train(resume=tmp_path / "nope")


def test_corrupt_checkpoint_raises_file_error(tmp_path):
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00{not json at all")
    for call in (gridppo.load_checkpoint, gridppo.Policy, gridppo.evaluate):
        with pytest.raises(gridppo.FileError) as e:
            call(bad)
        assert isinstance(e.value, OSError) and isinstance(e.value, gridppo.Error)
        assert str(bad) in str(e.value)


def test_bad_config_raises_value_error_with_the_clis_message(tmp_path):
    with pytest.raises(ValueError, match="did you mean 'ppo.lr'"):
        gridppo.train(overrides={"ppo.lrr": 1e-3}, out=tmp_path / "a")
    with pytest.raises(ValueError, match="ppo.lr"):
        gridppo.train(overrides={"ppo.lr": -1}, out=tmp_path / "b")
    with pytest.raises(ValueError, match="preset"):
        gridppo.train("phase9", out=tmp_path / "c")
    with pytest.raises(ValueError, match="episodes must be >= 1"):
        gridppo.evaluate(tmp_path, episodes=0)


def test_an_exception_in_the_callback_stops_the_run_and_propagates(tmp_path):
    def boom(update, metrics):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        gridppo.train(overrides={"ppo.n_steps": 256, "run.total_timesteps": 2048, "run.eval_episodes": 10},
                      out=tmp_path / "run", callback=boom)
    assert (tmp_path / "run" / "checkpoints" / "latest.safetensors").exists()


def test_thread_counts_have_the_clis_bound():
    with pytest.raises(ValueError, match=r"threads must be in \[0, 1024\] \(got 1025\)"):
        gridppo.VectorEnv(4, threads=1025)
    with pytest.raises(ValueError, match=r"threads must be in \[0, 1024\] \(got -1\)"):
        gridppo.VectorEnv(4, threads=-1)
