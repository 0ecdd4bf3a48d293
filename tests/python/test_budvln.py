"""The Python module (python/module.cc): VecEnv over a generated dataset,
its determinism across thread counts, the dataset tools, and its errors.
Run by ctest (tests/python/CMakeLists.txt) with PYTHONPATH at the build's
python/ folder."""
import json
import os
import subprocess

import numpy as np
import pytest

import budvln

BIN = os.environ.get("BUDVLN_BINARY", "")


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("data") / "tiny"
    summary = budvln.generate("tiny", str(root), seed=3, threads=1)
    assert summary["houses"] > 0
    return str(root)


def test_version_is_the_binarys():
    assert budvln.__version__
    if BIN:
        out = subprocess.run([BIN, "version"], check=True, capture_output=True, text=True).stdout
        assert out.splitlines()[0].startswith(f"budvln {budvln.__version__} ")


def test_vec_env_observations_have_their_shapes(data):
    env = budvln.VecEnv(data, "val_seen", num_envs=3, threads=2, seed=1)
    obs = env.reset()
    assert env.num_envs == 3
    assert obs["rgb"].shape == (3, 64, 64, 3) and obs["rgb"].dtype == np.uint8
    assert obs["depth"].shape == (3, 64, 64) and obs["depth"].dtype == np.float32
    assert obs["instruction_tokens"].dtype == np.int32 and obs["instruction_tokens"].shape[0] == 3
    assert len(obs["instruction"]) == 3 and all(isinstance(t, str) and t for t in obs["instruction"])
    assert obs["rgb"].max() > 0, "frames are not all black"
    assert not obs["rgb"].flags.writeable
    assert set(np.unique(obs["oracle_action"])) <= {0, 1, 2, 3}


def run(data, threads, steps=60, dense=True):
    """Follows the oracle for `steps` steps; returns frames, rewards, infos."""
    env = budvln.VecEnv(data, "val_seen", num_envs=4, threads=threads, seed=7, dense_reward=dense)
    obs = env.reset()
    frames, rewards, finished = [obs["rgb"].copy()], [], []
    for _ in range(steps):
        obs, reward, done, info = env.step(obs["oracle_action"].copy())
        frames.append(obs["rgb"].copy())
        rewards.append(reward.copy())
        finished += [i for d, i in zip(done, info) if d]
    return np.stack(frames), np.stack(rewards), finished


def test_same_seed_same_episodes_and_frames_whatever_the_threads(data):
    f1, r1, i1 = run(data, threads=1)
    f2, r2, i2 = run(data, threads=2)
    assert np.array_equal(f1, f2)
    assert np.array_equal(r1, r2)
    assert i1 == i2


def test_the_oracle_succeeds_and_episodes_report_their_metrics(data):
    _, rewards, finished = run(data, threads=2, steps=200)
    assert finished, "no episode ended in 200 oracle steps"
    for info in finished:
        assert set(info) >= {"episode_id", "ne", "os", "sr", "spl", "ndtw", "sdtw", "tl", "steps"}
    assert np.mean([i["sr"] for i in finished]) > 0.8
    # Dense reward: the oracle's steps bring it nearer; success adds the bonus.
    assert rewards.sum() > 0


def test_send_and_recv_step_while_python_runs(data):
    env = budvln.VecEnv(data, "val_seen", num_envs=2, threads=1, seed=1)
    obs = env.reset()
    env.send(obs["oracle_action"].copy())
    with pytest.raises(budvln.Error, match="pending"):
        env.reset()
    obs2, reward, done, info = env.recv()
    assert obs2["rgb"].shape == (2, 64, 64, 3)
    with pytest.raises(budvln.Error, match="no send"):
        env.recv()


def test_bad_actions_are_value_errors_naming_them(data):
    env = budvln.VecEnv(data, "val_seen", num_envs=2, threads=1)
    env.reset()
    with pytest.raises(ValueError, match="actions: expected 2"):
        env.step([1, 1, 1])
    with pytest.raises(ValueError, match="actions\\[1\\] is 7"):
        env.step([1, 7])
    with pytest.raises(ValueError, match="dtype"):
        env.step(np.array([0.5, 1.0]))


def test_errors_are_budvln_errors_with_the_cli_messages(data, tmp_path):
    with pytest.raises(budvln.Error, match="no_such_key"):
        budvln.VecEnv(data, "val_seen", config={"env": {"no_such_key": 1}})
    with pytest.raises(budvln.Error, match="nope"):
        budvln.read_dataset(data, "nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text("env: [1, 2\n")
    with pytest.raises(budvln.Error, match="bad.yaml"):
        budvln.VecEnv(data, "val_seen", config=str(bad))


def test_dataset_round_trip_and_predictions_metrics(data, tmp_path):
    episodes = budvln.read_dataset(data, "val_seen")
    assert episodes and {"episode_id", "instruction_text", "reference_path"} <= set(episodes[0])
    # The reference path as predictions: the metrics of a path that follows it.
    e = episodes[0]
    steps = [{"position": p, "heading": 0.0, "stop": False} for p in e["reference_path"]]
    steps[-1]["stop"] = True
    predictions = {str(e["episode_id"]): steps}
    path = tmp_path / "predictions.json"
    budvln.write_predictions(predictions, str(path))
    assert budvln.read_predictions(str(path))[str(e["episode_id"])][-1]["stop"] is True
    means, per = budvln.evaluate_predictions(data, "val_seen", str(path))
    assert means["episodes"] == 1
    assert per[e["episode_id"]]["sr"] == 1.0
    with pytest.raises(budvln.Error, match="episode 99999999"):
        budvln.evaluate_predictions(data, "val_seen", {"99999999": steps})


def test_render_gives_a_view(data):
    e = budvln.read_dataset(data, "val_seen")[0]
    rgb, depth = budvln.render(data, e["scene_id"], e["start_position"], 0.0)
    assert rgb.shape == (64, 64, 3) and depth.shape == (64, 64)
    assert rgb.max() > 0 and depth.max() > 0


def run_example(name, *args):
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    r = subprocess.run(["/usr/bin/python3", os.path.join(root, "examples", name), *args],
                       capture_output=True, text=True, env=dict(os.environ), timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_the_examples_run_at_a_tiny_size(data):
    out = run_example("random_agent.py", "--data", data, "--split", "val_seen", "--envs", "2",
                      "--steps", "300")
    assert "episodes: NE" in out
    out = run_example("il_torch.py", "--data", data, "--eval-split", "val_seen", "--envs", "2",
                      "--updates", "3", "--steps-per-update", "8", "--eval-episodes", "2")
    assert "update 3/3" in out and "val_seen, 2 episodes: NE" in out
