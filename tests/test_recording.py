"""Recording: episodes written as LeRobot v3.0, read back equal, durable across a SIGKILL and a
full disk, and replayed to the recorded trajectory."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from studio.camera import StereoRenderer
from studio.dataset import (
    IMAGE_KEYS,
    DatasetError,
    EpisodeData,
    LeRobotDataset,
    studio_features,
)
from studio.frames import pose, rot
from studio.gestures import EndingGesture
from studio.operator import OperatorInput, ScriptedOperator, hand_input
from studio.recorder import Recorder, record_headless
from studio.replay import Replayer
from studio.robot import SIDES, RobotSpec
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop, TickSample
from tests.conftest import wait_until

FIXTURE = Path(__file__).parent / "fixtures" / "lerobot_v3_sample"
HW = (48, 64)
#: PSNR of decoded frames against what was rendered (AV1 at crf 30 on 64x48 renders: measured
#: worst 26.7 dB, mean about 30 dB; larger images do better, see benchmarks/RESULTS.md).
MIN_PSNR_DB, MIN_MEAN_PSNR_DB = 25.0, 28.0


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(float) - b.astype(float)) ** 2))
    return 99.0 if mse == 0 else 10 * np.log10(255.0**2 / mse)


def _setup(spec: RobotSpec, root: Path, every: int = 2):
    backend = MujocoBackend(spec)
    loop = TeleopLoop(spec, backend)
    rec = Recorder(
        root,
        studio_features(spec.action_names, HW, backend.state_size),
        round(60 / every),
        HW,
        frame_every=every,
        robot_type=spec.name,
        task="sort the cans",
        model=backend.model,
    )
    return backend, loop, rec, StereoRenderer(backend.model, HW[1], HW[0])


def _record(spec: RobotSpec, root: Path, seconds: float = 1.0, every: int = 2, camera: bool = False):
    """Record one scripted episode: frames as samples (images rendered when saved) or, with
    ``camera``, with images as a camera gives them. Returns what went in: (sample, images)."""
    backend, loop, rec, renderer = _setup(spec, root, every)
    seen: list[tuple[TickSample, np.ndarray]] = []
    on_sample, on_frame = rec.on_sample, rec.on_frame

    def spy_sample(sample: TickSample) -> None:
        if sample.tick % every == 0 and rec.status.state == "recording":
            seen.append((sample, renderer.render(backend.qpos_of(sample.sim_state))))
        on_sample(sample)

    def spy_frame(sample: TickSample, images: np.ndarray, stamp: float) -> None:
        seen.append((sample, images.copy()))
        on_frame(sample, images, stamp)

    rec.on_sample, rec.on_frame = spy_sample, spy_frame  # type: ignore[method-assign]
    try:
        op = ScriptedOperator.for_loop(loop)
        record_headless(loop, op, rec, seconds, renderer=renderer if camera else None)
        rec.wait_saved()
    finally:
        rec.close()
        renderer.close()
    return seen


@pytest.mark.parametrize("camera", [False, True], ids=["rendered-from-states", "camera-frames"])
def test_recorded_episode_reads_back_equal(spec: RobotSpec, tmp_path: Path, camera: bool):
    seen = _record(spec, tmp_path / "ds", camera=camera)
    ds = LeRobotDataset(tmp_path / "ds")
    assert ds.num_episodes == 1 and ds.num_frames == len(seen) == 30
    fr = ds.frames(0)
    for key, get in [
        ("observation.state", lambda s: s.q),
        ("observation.velocity", lambda s: s.qd),
        ("action", lambda s: s.action),
        ("sim.state", lambda s: s.sim_state),
    ]:
        want = np.stack([get(s) for s, _ in seen]).astype(np.float32)
        np.testing.assert_array_equal(fr[key], want, err_msg=key)
    head = np.stack([s.input.head.reshape(16) for s, _ in seen if s.input is not None]).astype(np.float32)
    np.testing.assert_array_equal(fr["operator.head"], head)
    np.testing.assert_array_equal(fr["operator.tracked"], np.ones((len(seen), 2)))
    np.testing.assert_array_equal(fr["frame_index"], np.arange(len(seen)))
    np.testing.assert_allclose(fr["timestamp"], np.arange(len(seen)) / 30, atol=1e-6)
    # one frame every 2 ticks of 1/60 s, exactly: state and images are of the same tick
    np.testing.assert_allclose(np.diff(fr["sim.time"]), 1 / 30, atol=2e-3)
    assert [s.tick for s, _ in seen] == list(range(0, 60, 2))
    for cam, key in enumerate(IMAGE_KEYS):
        video = ds.video(0, key)
        assert video.shape == (len(seen), *HW, 3), "video and table frame counts differ"
        psnr = [_psnr(video[i], img[cam]) for i, (_, img) in enumerate(seen)]
        assert min(psnr) > MIN_PSNR_DB and np.mean(psnr) > MIN_MEAN_PSNR_DB, f"{key}: PSNR {psnr}"
    stats = ds.stats()
    assert stats["observation.state"]["count"] == [len(seen)]
    np.testing.assert_allclose(stats["action"]["mean"], fr["action"].mean(0), rtol=1e-4, atol=1e-6)


def test_reads_lerobots_own_dataset():
    ds = LeRobotDataset(FIXTURE)
    assert ds.num_episodes == 2 and ds.fps == 30
    assert ds.tasks() == ["sort the cans", "insert the cans"]
    for e in range(2):
        fr = ds.frames(e)
        i = np.arange(30)
        np.testing.assert_allclose(fr["observation.state"][:, 0], e + i / 100, atol=1e-6)
        np.testing.assert_allclose(fr["action"][:, 0], e + (i + 1) / 100, atol=1e-6)
        left, right = (ds.video(e, k) for k in IMAGE_KEYS)
        assert left.shape == right.shape == (30, 48, 64, 3)
        assert _psnr(left[-1], right[-1][:, ::-1]) > 25  # the right image is the left one mirrored
        assert left[-1, ..., 0].mean() > left[0, ..., 0].mean()  # the red bar grows


def test_writes_the_layout_lerobot_writes(tmp_path: Path, spec: RobotSpec):
    _record(spec, tmp_path / "ds", seconds=0.2)
    ours, theirs = tmp_path / "ds", FIXTURE
    info, ref = (json.loads((p / "meta/info.json").read_text()) for p in (ours, theirs))
    assert set(ref) <= set(info)
    for k in ("codebase_version", "data_path", "video_path", "chunks_size"):
        assert info[k] == ref[k]
    for k in ("action", "observation.state", *IMAGE_KEYS, "timestamp", "index", "task_index"):
        assert set(info["features"][k]) == set(ref["features"][k])
        assert info["features"][k]["dtype"] == ref["features"][k]["dtype"]
    rel = "data/chunk-000/file-000.parquet"
    a, b = pq.read_schema(ours / rel), pq.read_schema(theirs / rel)
    for name in ("timestamp", "frame_index", "episode_index", "index", "task_index"):
        assert a.field(name).type == b.field(name).type
    assert str(a.field("action").type).startswith("fixed_size_list<element: float>")
    rel = "meta/episodes/chunk-000/file-000.parquet"
    cols, ref_cols = (set(pq.read_schema(p / rel).names) for p in (ours, theirs))
    assert {c for c in ref_cols if not c.startswith("stats/")} <= cols
    assert {c for c in ref_cols if c.startswith("stats/action/")} <= cols
    a, b = (pq.read_schema(p / "meta/tasks.parquet") for p in (ours, theirs))
    assert a.names == b.names
    meta_a, meta_b = (json.loads(s.metadata[b"pandas"]) for s in (a, b))
    for k in ("index_columns", "column_indexes", "columns"):
        assert meta_a[k] == meta_b[k]


_KILL_SCRIPT = """
import os, sys, time
os.environ.setdefault("MUJOCO_GL", "egl")
from studio.robot import load_robot
from studio.operator import ScriptedOperator
from studio.recorder import record_headless
sys.path[:0] = [{tests!r}, os.path.dirname({tests!r})]  # test_recording, and the tests package
from test_recording import _setup

def main():
    spec = load_robot("h1_standin")
    backend, loop, rec, renderer = _setup(spec, {root!r})
    op = ScriptedOperator.for_loop(loop)
{body}
    print("ready", flush=True)
    time.sleep(60)

if __name__ == "__main__":
    main()
"""


@contextlib.contextmanager
def _kill_when_ready(tmp_path: Path, root: Path, body: str) -> Iterator[None]:
    """Run a recorder in a process that does ``body`` (code inside ``main``), then SIGKILL it."""
    script = tmp_path / "kill.py"
    script.write_text(
        _KILL_SCRIPT.format(
            tests=str(Path(__file__).parent), root=str(root), body=textwrap.indent(body, "    ")
        )
    )
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout is not None and p.stdout.readline().strip() == "ready"
        yield
    finally:
        os.kill(p.pid, signal.SIGKILL)
        p.wait()


def test_sigkill_mid_episode_keeps_earlier_episodes_and_appends(tmp_path: Path, spec: RobotSpec):
    if spec.name != "h1_standin":
        pytest.skip("one robot is enough")
    root = tmp_path / "ds"
    body = """
record_headless(loop, op, rec, 0.5)
rec.wait_saved()
rec.start()  # episode 1: frames spooled, never saved
for i in range(40):
    loop.inputs.put(op(1 + i / 60))
    loop.tick(now=loop.inputs.get().stamp)
    s = loop.samples.get()
    rec.on_frame(s, renderer.render(backend.qpos_of(s.sim_state)), time.time())
time.sleep(0.5)
"""
    with _kill_when_ready(tmp_path, root, body):
        spooled = {p.suffix for p in (root / ".spool").glob("episode-*")}
        assert spooled == {".raw", ".cols"}, "the episode in progress is spooled, images and columns"
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 1 and ds.num_frames == 15
    assert ds.video(0, IMAGE_KEYS[0]).shape[0] == 15
    # a restarted recorder cleans up and appends after the last complete episode
    seen = _record(spec, root, seconds=0.5)
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 2 and ds.num_frames == 15 + len(seen)
    assert ds.frames(1)["episode_index"][0] == 1 and ds.frames(1)["index"][0] == 15
    assert not list((root / ".spool").glob("episode-*"))


def test_an_episode_still_queued_for_saving_when_killed_is_saved_at_the_next_start(
    tmp_path: Path, spec: RobotSpec
):
    if spec.name != "h1_standin":
        pytest.skip("one robot is enough")
    root = tmp_path / "ds"
    body = """
rec.start()
rec.annotate(operator="scripted")
for i in range(30):
    loop.inputs.put(op(i / 60))
    loop.tick(now=loop.inputs.get().stamp)
    rec.on_sample(loop.samples.get())
time.sleep(0.5)
rec.stop()  # finished: queued for a save process that is still starting
"""
    with _kill_when_ready(tmp_path, root, body):
        pass
    assert not (root / "meta" / "info.json").exists(), "the save had not begun when it was killed"
    assert {m.suffix for m in (root / ".spool").glob("episode-*")} == {".cols", ".json"}
    _backend, _loop, rec, renderer = _setup(spec, root)
    try:
        assert rec.status.saving == 1 and "had not saved" in rec.status.messages[-1]
        rec.wait_saved()
    finally:
        rec.close()
        renderer.close()
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 1 and ds.num_frames == 15  # every second tick of 30
    assert ds.video(0, IMAGE_KEYS[0]).shape[0] == 15
    assert ds.episodes()[0]["studio/operator"] == "scripted"  # its metadata came along
    assert not list((root / ".spool").glob("episode-*"))


_ORPHAN = """
import multiprocessing, os, sys, time

def child(flag):
    while not os.path.exists(flag + ".go"):  # until its parent is gone
        time.sleep(0.02)
    from studio.camera import die_with_parent
    die_with_parent()
    open(flag, "w").write("went on")

if __name__ == "__main__":
    p = multiprocessing.get_context("spawn").Process(target=child, args=(sys.argv[1],))
    p.start()
    print(p.pid, flush=True)
    os._exit(0)  # killed, as far as the child can tell: nothing waits for it
"""


def test_a_save_process_whose_studio_died_before_it_started_does_not_go_on(tmp_path: Path):
    """A save process the studio started just before it was killed must not take the episode
    queued for it: the next studio saves that one, and two saves of one episode lose its video."""
    script, flag = tmp_path / "parent.py", tmp_path / "flag"
    script.write_text(_ORPHAN)
    parent = subprocess.Popen([sys.executable, str(script), str(flag)], stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    pid = int(parent.stdout.readline())  # the child holds the pipe open: read its one line
    assert parent.wait(timeout=60) == 0
    Path(str(flag) + ".go").touch()
    assert wait_until(lambda: not _alive(pid), timeout=30), "the orphaned child did not exit"
    assert not flag.exists(), "an orphaned child went on after its parent died"


_THREAD_SPAWNED = """
import multiprocessing, os, sys, threading, time

def child(flag):
    from studio.camera import die_with_parent
    die_with_parent()
    open(flag + ".ready", "w").close()
    time.sleep(1.0)  # past the end of the thread that started it
    open(flag, "w").write("went on")
    time.sleep(60)  # until the parent dies

if __name__ == "__main__":
    box = []
    def start():
        p = multiprocessing.get_context("spawn").Process(target=child, args=(sys.argv[1],))
        p.start()
        box.append(p)
        while not os.path.exists(sys.argv[1] + ".ready"):  # the child has asked to die with us
            time.sleep(0.02)
    t = threading.Thread(target=start)
    t.start()
    t.join()  # the thread that started the child is gone; the parent lives on
    print(box[0].pid, flush=True)
    sys.stdin.readline()  # until the test ends it
    os._exit(0)
"""


def test_a_child_outlives_the_thread_that_started_it_and_ends_with_its_parent(tmp_path: Path):
    """A save process started from the recorder's thread goes on when that thread ends (the
    recorder closing, the studio alive), and still ends when the studio process dies."""
    script, flag = tmp_path / "parent.py", tmp_path / "flag"
    script.write_text(_THREAD_SPAWNED)
    parent = subprocess.Popen(
        [sys.executable, str(script), str(flag)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert parent.stdin is not None and parent.stdout is not None
    pid = int(parent.stdout.readline())
    assert wait_until(flag.exists, timeout=60), "the child died with the thread that started it"
    assert _alive(pid)
    parent.kill()
    parent.wait(timeout=30)
    assert wait_until(lambda: not _alive(pid), timeout=30), "the child outlived its parent"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped) counts as gone
    with contextlib.suppress(OSError):
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    return False


def test_interrupted_save_leaves_nothing_counted(tmp_path: Path, spec: RobotSpec):
    if spec.name != "h1_standin":
        pytest.skip("one robot is enough")
    root = tmp_path / "ds"
    _record(spec, root, seconds=0.3)
    # what a save killed half way leaves: the next episode's files, some under temporary names
    for rel in ("data/chunk-000/file-001.parquet", "meta/episodes/chunk-000/file-001.parquet"):
        shutil.copy(root / rel.replace("001", "000"), root / rel)
    shutil.copy(root / "meta/info.json", root / "meta/info.json.partial")
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 1 and len(ds.episodes()) == 1
    removed = ds.repair()
    assert len(removed) == 3 and not (root / "data/chunk-000/file-001.parquet").exists()


def test_unwritable_dataset_path_is_reported(tmp_path: Path, spec: RobotSpec):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    backend = MujocoBackend(spec)
    rec = Recorder(blocker / "ds", studio_features(spec.action_names, HW, backend.state_size), 30, HW)
    try:
        with pytest.raises(DatasetError, match="cannot record into"):
            rec.start()
        assert rec.status.error is not None and rec.status.state == "idle"
    finally:
        rec.close()


_FULL_SCRIPT = textwrap.dedent(
    """
    import resource, signal, sys
    import numpy as np
    from studio.dataset import DatasetError, EpisodeData, LeRobotDataset, studio_features
    feats = studio_features([f"j{{i}}" for i in range(4)], (48, 64), 10)
    ds = LeRobotDataset({root!r}, feats, 30)
    def episode(n):
        cols = {{f.key: np.random.rand(n, *f.shape) for f in feats if not f.video}}
        return EpisodeData(cols, np.random.randint(0, 255, (n, 2, 48, 64, 3), np.uint8), "t")
    ds.append(episode(10))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead (EFBIG)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
    try:
        ds.append(episode(200))
    except DatasetError as e:
        print("error:", e)
    """
)


def test_full_disk_is_reported_and_loses_nothing(tmp_path: Path):
    root = tmp_path / "ds"
    script = tmp_path / "full.py"
    script.write_text(_FULL_SCRIPT.format(root=str(root)))
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert "error: could not save episode 1" in out.stdout, out.stdout + out.stderr
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 1 and ds.frames(0)["action"].shape == (10, 4)
    assert not [p for p in root.rglob("*") if p.name.endswith(".partial") or "file-001" in p.name]


@pytest.mark.parametrize("every, tol", [(1, 1e-5), (2, 0.05)])
def test_replay_reproduces_the_recorded_trajectory(spec: RobotSpec, tmp_path: Path, every: int, tol: float):
    """Recorded at the control rate, a replay is exact (float32 storage); at half the rate it
    differs by what the unrecorded in-between commands did (measured max 0.023 rad)."""
    _record(spec, tmp_path / "ds", seconds=1.5, every=every)
    res = Replayer(tmp_path / "ds", 0, MujocoBackend(spec)).run()
    assert res.error.max() < tol, f"max joint error {res.error.max():.2e}"


def test_replay_rejects_another_robot(tmp_path: Path):
    from studio.robot import load_robot

    _record(load_robot("h1_standin"), tmp_path / "ds", seconds=0.2)
    with pytest.raises(DatasetError, match="another robot"):
        Replayer(tmp_path / "ds", 0, MujocoBackend(load_robot("gr1_gripper")))


def test_append_rejects_bad_episodes(tmp_path: Path):
    feats = studio_features(["a", "b"], HW, None)
    ds = LeRobotDataset(tmp_path / "ds", feats, 30)
    cols = {f.key: np.zeros((5, *f.shape)) for f in feats if not f.video}
    with pytest.raises(DatasetError, match="rows"):
        ds.append(EpisodeData(cols | {"action": np.zeros((4, 2))}, np.zeros((5, 2, *HW, 3), np.uint8), "t"))
    with pytest.raises(DatasetError, match="lacks"):
        ds.append(EpisodeData({"action": np.zeros((5, 2))}, np.zeros((5, 2, *HW, 3), np.uint8), "t"))
    assert ds.num_episodes == 0
    ds.append(EpisodeData(cols, np.zeros((5, 2, *HW, 3), np.uint8), "t"))
    with pytest.raises(DatasetError, match="other features"):
        LeRobotDataset(tmp_path / "ds", studio_features(["a"], HW, None))


# -- the ending gesture ---------------------------------------------------------------------


def _hands_input(palms_up: bool, curl: float, stamp: float) -> OperatorInput:
    hands = []
    for k, side in enumerate(SIDES):
        R = rot("x", np.pi) if palms_up else np.eye(3)  # back of the hand down: palm up
        T = pose(R, (0.4, 0.25 if k == 0 else -0.25, 1.1))
        hands.append(hand_input(side, T, curl=curl))
    return OperatorInput(np.eye(4), (hands[0], hands[1]), stamp)


def test_ending_gesture_fires_once_after_the_hold():
    g = EndingGesture(hold=1.0)
    fired = [g.update(_hands_input(True, 0.0, t)) for t in np.arange(0, 2.0, 0.05)]
    assert sum(fired) == 1 and fired.index(True) == 20
    assert not g.update(_hands_input(False, 0.0, 2.1))  # released
    assert g.since is None


@pytest.mark.parametrize("palms_up, curl", [(False, 0.0), (True, 1.0)])
def test_ending_gesture_needs_open_hands_palms_up(palms_up: bool, curl: float):
    g = EndingGesture(hold=0.5)
    assert not any(g.update(_hands_input(palms_up, curl, t)) for t in np.arange(0, 2.0, 0.05))


def test_ending_gesture_ends_and_trims_the_episode(tmp_path: Path):
    from studio.robot import load_robot

    spec = load_robot("h1_standin")
    _backend, loop, rec, renderer = _setup(spec, tmp_path / "ds", every=2)
    op = ScriptedOperator.for_loop(loop)

    def operator(t: float) -> OperatorInput:
        inp = op(t)
        if t < 1.0:
            return inp
        # hands where they are, turned palms up, fingers open
        hands = tuple(
            hand_input(s, pose(rot("x", np.pi), xr_wrist(inp, k)[:3, 3]), curl=0.0)
            for k, s in enumerate(SIDES)
        )
        return OperatorInput(inp.head, (hands[0], hands[1]), 100.0 + t, inp.seq, "scripted")

    from studio.frames import xr_to_robot

    def xr_wrist(inp: OperatorInput, k: int) -> np.ndarray:
        h = inp.hands[k]
        assert h is not None
        return xr_to_robot(h.wrist)

    try:
        record_headless(loop, operator, rec, 5.0)
        deadline = time.time() + 60
        while rec.status.episodes < 1 and time.time() < deadline:
            time.sleep(0.1)
        rec.wait_saved()
    finally:
        rec.close()
        renderer.close()
    ds = LeRobotDataset(tmp_path / "ds")
    assert ds.num_episodes == 1
    # the frames of the hold (from t = 1 s) are not part of the task: 30 frames at 30 fps remain
    assert ds.num_frames == 30


def test_video_encoding_never_runs_above_the_control_loop(tmp_path: Path):
    """SVT-AV1, run with the right to (as root, as in CI and on many robots), makes its threads
    and the thread that first encodes SCHED_FIFO at priority 99, above the control loop; the
    writer puts them back (checked in a fresh process, every thread, while and after encoding)."""
    code = textwrap.dedent(
        f"""
        import os
        from pathlib import Path
        import numpy as np
        from studio.dataset import VideoWriter, _realtime_threads
        before = os.sched_getscheduler(0)
        w = VideoWriter(Path({str(tmp_path)!r}) / "v.mp4", 30, (96, 128))
        for i in range(8):
            w.write(np.full((96, 128, 3), 10 * i, np.uint8))
            assert not _realtime_threads(), (i, _realtime_threads())
        w.close()
        assert not _realtime_threads() and os.sched_getscheduler(0) == before
        print("ok", w.frames)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "ok 8" in out.stdout, out.stdout + out.stderr


def test_the_save_process_starts_the_encoder_with_no_real_time_thread_at_all(tmp_path: Path):
    """Put back is too late: until then the first frame's encoding ran at SCHED_FIFO 99. The save
    process starts the encoder as nobody (SVT-AV1 asks for real time only as root), so no thread
    is ever real-time, the video is whole, and the process is root again after."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        pytest.skip("the encoder asks for real time only when run as root")
    code = textwrap.dedent(
        f"""
        import os
        from pathlib import Path
        import numpy as np
        import studio.dataset as ds
        seen = []
        ds._leave_realtime = lambda policy: seen.append(len(ds._realtime_threads()))
        ds.VideoWriter.start_unprivileged = True
        w = ds.VideoWriter(Path({str(tmp_path)!r}) / "v.mp4", 30, (96, 128))
        for i in range(8):
            w.write(np.full((96, 128, 3), 10 * i, np.uint8))
        w.close()
        assert seen == [0] and os.geteuid() == 0, (seen, os.geteuid())
        print("ok", len(ds.decode_video(Path({str(tmp_path)!r}) / "v.mp4")))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "ok 8" in out.stdout, out.stdout + out.stderr


def test_the_save_process_runs_at_the_lowest_priority():
    """The process that renders and encodes saved episodes runs SCHED_IDLE (nice 19 where that is
    not there), never real-time, with one encoder thread and one GL worker thread."""
    code = (
        "import os; from studio.recorder import _worker_init; from studio.dataset import VideoWriter; "
        "_worker_init(); p = os.sched_getscheduler(0); "
        "print(p == os.SCHED_IDLE or (p == os.SCHED_OTHER and os.nice(0) == 19), "
        "VideoWriter.threads, os.environ['LP_NUM_THREADS'])"
    )
    env = {k: v for k, v in os.environ.items() if k != "LP_NUM_THREADS"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0 and out.stdout.split() == ["True", "1", "1"], out.stdout + out.stderr


def _tiny_dataset(root: Path, backend: MujocoBackend, robot: str, action_names: list[str]) -> None:
    """A one-episode dataset of the tiny robot's sizes, recorded as ``robot`` with ``action_names``."""
    feats = studio_features(action_names, HW, backend.state_size)
    ds = LeRobotDataset(root, feats, 30, robot, {"studio": {"robot": robot, "scene": "none"}})
    cols = {f.key: np.zeros((3, *f.shape)) for f in feats if not f.video}
    ds.append(EpisodeData(cols, np.zeros((3, 2, *HW, 3), np.uint8), "t"))


def test_a_dataset_of_another_robot_or_layout_is_refused_naming_both(tiny_robot: Path, tmp_path: Path):
    """Same sizes, so nothing else would notice: a replay, and a recorder about to append, refuse
    a dataset whose robot or action layout is not this robot's, and say whose it is."""
    from studio.robot import load_robot

    spec = load_robot(tiny_robot)
    backend = MujocoBackend(spec, scene=None)
    names = list(spec.action_names)
    swapped = [names[1], names[0], *names[2:]]
    _tiny_dataset(tmp_path / "layout", backend, spec.name, swapped)
    _tiny_dataset(tmp_path / "robot", backend, "other", names)
    _tiny_dataset(tmp_path / "same", backend, spec.name, names)
    layout = r"robot 'tiny' \(9 actions\), not 'tiny' \(9 actions\); action 0 is 'left_b_joint' there, 'left_a_joint' here"
    robot = r"another robot or action layout: robot 'other' \(9 actions\), not 'tiny'"
    for folder, message in (("layout", layout), ("robot", robot)):
        with pytest.raises(DatasetError, match=message):
            Replayer(tmp_path / folder, 0, backend)
        with pytest.raises(DatasetError, match=message):
            Recorder(
                tmp_path / folder,
                studio_features(names, HW, backend.state_size),
                30,
                HW,
                robot_type=spec.name,
                model=backend.model,
            )
    assert len(Replayer(tmp_path / "same", 0, backend)) == 3


# -- refused at start, not after the take; memory flat over a long one ---------------------
def _recorder(spec: RobotSpec, root: Path) -> Recorder:
    backend = MujocoBackend(spec)
    feats = studio_features(spec.action_names, HW, backend.state_size)
    return Recorder(root, feats, 30, HW, robot_type=spec.name, model=backend.model)


@pytest.mark.parametrize("blocked", ["meta", "data", "videos", ".spool"])
def test_a_dataset_with_a_file_where_a_folder_should_be_is_refused_at_start(tmp_path: Path, blocked: str):
    from studio.robot import load_robot

    spec = load_robot("h1_standin")
    root = tmp_path / "ds"
    root.mkdir()
    (root / blocked).write_text("in the way")
    rec = _recorder(spec, root)
    try:
        with pytest.raises(DatasetError, match=f"cannot record into {root}: .*{blocked}"):
            rec.start()
        assert rec.status.state == "idle" and blocked in (rec.status.error or "")
    finally:
        rec.close()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_dataset_is_refused_at_start(tmp_path: Path):
    from studio.robot import load_robot

    root = tmp_path / "ds"
    _record(load_robot("h1_standin"), root, seconds=0.2)
    (root / "data" / "chunk-000").chmod(0o555)
    rec = _recorder(load_robot("h1_standin"), root)
    try:
        with pytest.raises(DatasetError, match=r"cannot record into .*Permission denied"):
            rec.start()
    finally:
        (root / "data" / "chunk-000").chmod(0o755)
        rec.close()


_NO_SPACE_SCRIPT = textwrap.dedent(
    """
    import resource, signal
    import os, sys
    sys.path[:0] = [{tests!r}, os.path.dirname({tests!r})]  # test_recording, and the tests package
    from studio.dataset import DatasetError
    from studio.robot import load_robot
    from test_recording import _recorder
    rec = _recorder(load_robot("h1_standin"), {root!r})
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead (EFBIG)
    resource.setrlimit(resource.RLIMIT_FSIZE, (1000, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
    try:
        rec.start()
        print("started:", rec.status.state)
    except DatasetError as e:
        print("refused:", e, rec.status.state)
    rec.close()
    """
)


def test_a_disk_that_takes_no_more_is_refused_at_start(tmp_path: Path):
    """No file may grow past 1000 bytes (as a full disk: writes fail): the start says so."""
    script = tmp_path / "nospace.py"
    script.write_text(_NO_SPACE_SCRIPT.format(tests=str(Path(__file__).parent), root=str(tmp_path / "ds")))
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert "refused: cannot record into" in out.stdout and out.stdout.strip().endswith("idle"), (
        out.stdout + out.stderr
    )


def test_a_long_take_holds_no_more_memory_than_a_short_one(tmp_path: Path):
    """Frames go to disk as they come: 4000 more frames (2 min at 30 fps) add under 1 MB of
    Python allocations (in memory they took about 8 KB each: 30 MB here, 690 MB an hour), and
    the episode saved is every frame given, in order."""
    import dataclasses
    import tracemalloc

    from studio.robot import load_robot

    spec = load_robot("h1_standin")
    _backend, loop, rec, renderer = _setup(spec, tmp_path / "ds", every=1)
    renderer.close()
    op = ScriptedOperator.for_loop(loop)
    samples = []
    for i in range(60):
        loop.inputs.put(op(i / 60))
        loop.tick(now=loop.inputs.get().stamp)
        samples.append(loop.samples.get())

    def feed(start: int, n: int) -> None:
        for t in range(start, start + n):
            rec.on_sample(dataclasses.replace(samples[t % len(samples)], tick=t))
        assert wait_until(lambda: rec._queue.qsize() == 0 and rec.status.frames == start + n, 60)

    tracemalloc.start()
    try:
        rec.start()
        feed(0, 500)  # warm: the queue, the spool's buffer
        before = tracemalloc.get_traced_memory()[0]
        feed(500, 4000)
        grown = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    try:
        assert grown < 1_000_000, f"{grown / 1e6:.1f} MB for 4000 frames"
        cols_spool = list((tmp_path / "ds" / ".spool").glob("*.cols"))
        assert len(cols_spool) == 1 and cols_spool[0].stat().st_size > 4000 * 100
        rec.stop(keep=30)  # the first 30 (a short save), read back equal to what went in
        rec.wait_saved()
    finally:
        rec.close()
    ds = LeRobotDataset(tmp_path / "ds")
    got = ds.frames(0)
    for key, field in (("action", "action"), ("observation.state", "q"), ("sim.state", "sim_state")):
        want = np.stack([getattr(samples[t], field) for t in range(30)]).astype(np.float32)
        np.testing.assert_array_equal(got[key], want)
    assert not list((tmp_path / "ds" / ".spool").glob("episode-*")), "the spool is gone once saved"
