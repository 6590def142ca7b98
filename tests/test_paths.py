"""Names a client gives that name files: datasets only under the operator's data root, robots and
scenes only from the server's lists; each refusal says why, counts, and changes nothing."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from studio.config import ServeConfig
from studio.errors import InputError, StudioError
from studio.paths import DataRoot, choose
from studio.server.actions import Studio
from studio.server.commands import PolicyCommand, RecordCommand
from studio.session import SessionConfig

#: What a client might send as a dataset, and the reason each is refused.
BAD_DATASETS = [
    ("", "dataset_empty"),
    ("   ", "dataset_empty"),
    (".", "dataset_empty"),
    ("..", "dataset_dotdot"),
    ("../..", "dataset_dotdot"),
    ("../elsewhere", "dataset_dotdot"),
    ("ok/../../elsewhere", "dataset_dotdot"),
    ("..\\elsewhere", "dataset_dotdot"),
    ("/etc", "dataset_outside"),
    ("/tmp/elsewhere", "dataset_outside"),
    ("~/elsewhere", "dataset_characters"),
    ("x" * 300, "dataset_too_long"),
    ("a/b/c/d/e", "dataset_too_long"),
    (".spool", "dataset_characters"),
    ("ds\x00", "dataset_characters"),
    ("ds\nname", "dataset_characters"),
    ("ds;rm -rf", "dataset_characters"),
    ("ds ", "dataset_characters"),
]


@pytest.mark.parametrize("name, reason", BAD_DATASETS, ids=[repr(n[:12]) for n, _ in BAD_DATASETS])
def test_a_dataset_outside_the_root_or_oddly_named_is_refused_with_its_reason(tmp_path: Path, name, reason):
    root = DataRoot(tmp_path / "datasets")
    with pytest.raises(InputError, match=f"^{reason}: .*datasets live under {root.root}"):
        root.dataset(name)


def test_a_dataset_under_the_root_resolves_there(tmp_path: Path):
    root = DataRoot(tmp_path / "datasets")
    assert root.dataset("h1-can_sorting") == root.root / "h1-can_sorting"
    assert root.dataset("team/take 2") == root.root / "team" / "take 2"
    assert root.dataset(str(root.root / "abs")) == root.root / "abs"  # absolute, but inside
    assert root.dataset("ok/./there") == root.root / "ok" / "there"


def test_a_symlink_out_of_the_root_is_refused(tmp_path: Path):
    (tmp_path / "datasets").mkdir()
    (tmp_path / "outside").mkdir()
    os.symlink(tmp_path / "outside", tmp_path / "datasets" / "link")
    root = DataRoot(tmp_path / "datasets")
    with pytest.raises(InputError, match=r"^dataset_outside"):
        root.dataset("link/ds")
    # and a root given through a symlink is the folder it points to
    os.symlink(tmp_path / "datasets", tmp_path / "alias")
    assert DataRoot(tmp_path / "alias").dataset("ds") == (tmp_path / "datasets" / "ds").resolve()


def test_names_come_only_from_their_list():
    robots = {"h1_standin": "h1_standin", "mine": "/home/me/robots/mine"}
    assert choose("robot", "mine", robots) == "/home/me/robots/mine"
    for bad in ("../robots/mine", "/home/me/robots/mine", "h1_standin/../mine", ""):
        with pytest.raises(InputError, match=r"^robot_unknown: unknown robot .*; robots: h1_standin, mine"):
            choose("robot", bad, robots)


def test_the_operators_dataset_must_be_under_the_operators_root(tmp_path: Path):
    with pytest.raises(StudioError, match="not under the data root"):
        SessionConfig(dataset=str(tmp_path / "a" / "ds"), data_root=str(tmp_path / "b"))
    cfg = SessionConfig(robot="h1_standin", dataset=str(tmp_path / "a" / "ds"))
    assert cfg.dataset_root().root == (tmp_path / "a").resolve()  # the default: the dataset's folder
    cfg = SessionConfig(robot="h1_standin", scene="can_sorting", data_root=str(tmp_path / "b"))
    assert cfg.dataset_path() == (tmp_path / "b").resolve() / "h1_standin-can_sorting"


# -- through the server's one place for actions (no HTTP: see tests/browser/test_gate.py) ---
@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Studio]:
    root = tmp_path_factory.mktemp("paths")
    app = Studio(
        SessionConfig(robot="h1_standin", scene="can_sorting", dataset=str(root / "ds"), width=64, height=48),
        ServeConfig(),
    )
    yield app
    app.session.recorder.close()


def test_the_server_refuses_bad_datasets_and_the_status_stays(server: Studio):
    actor = server.control.issue("api", "API client {n}")
    server.control.take(actor)
    before = server.record(actor, RecordCommand.STATUS)
    for name, reason in BAD_DATASETS:
        with pytest.raises(InputError, match=f"^{reason}"):
            server.record(actor, RecordCommand.START, task="other task", dataset=name)
        # nothing changed: not the dataset, not the task, and nothing started
        assert server.record(actor, RecordCommand.STATUS) == before, name
    counts = server.rejected.of("names")
    assert sum(counts.values()) == len(BAD_DATASETS)
    assert counts["dataset_dotdot"] == sum(r == "dataset_dotdot" for _, r in BAD_DATASETS)
    st = server.record(actor, RecordCommand.STATUS, dataset="other")
    assert st["dataset"] == str(server.session.data_root.root / "other") == str(server.session.recorder.root)


def test_the_server_switches_only_to_listed_robots_and_scenes(server: Studio, tmp_path: Path):
    actor = server.control.issue("api", "API client {n}")
    server.control.take(actor)
    xml = tmp_path / "scene.xml"
    xml.write_text("<mujoco/>")
    session = server.session
    for kind, bad in [
        ("scene", "../scenes/folding"),
        ("scene", str(xml)),
        ("scene", "can_sorting/../folding"),
        ("robot", "../robots/h1_inspire"),
        ("robot", str(tmp_path)),
    ]:
        with pytest.raises(InputError, match=f"^{kind}_unknown: unknown {kind}"):
            server.switch(actor, **{kind: bad})
        assert server.session is session  # nothing stopped, nothing loaded
    assert server.rejected.of("names")["scene_unknown"] == 3
    assert "can_sorting" in server.scenes and "h1_standin" in server.robots


def test_a_policy_starts_only_from_a_listed_checkpoint(server: Studio, tmp_path: Path):
    actor = server.control.issue("api", "API client {n}")
    server.control.take(actor)
    for bad in ("/etc/passwd", str(tmp_path / "last.pt"), "../policies/x/last.pt"):
        with pytest.raises(InputError, match=r"^checkpoint_unknown: unknown checkpoint"):
            server.policy(actor, PolicyCommand.START, bad)
    assert server.rollouts == {}


def test_without_torch_the_shipped_policy_is_listed_and_starting_it_says_what_to_install(tmp_path: Path):
    """The README's first command installs no torch: the Policy panel still lists the policy
    the default robot ships, and Start (or Train) is refused with what to install, not a
    server error (a child process in which ``import torch`` fails, as it does there)."""
    import subprocess
    import sys

    code = f"""
import sys
sys.modules["torch"] = None  # `import torch` now raises ImportError
from studio.config import ServeConfig
from studio.errors import StudioError
from studio.server.actions import Studio
from studio.server.commands import PolicyCommand
from studio.session import SessionConfig
app = Studio(SessionConfig(dataset={str(tmp_path / "ds")!r}, width=64, height=48), ServeConfig())
listed = app.policy_status()["checkpoints"]
assert listed and listed[0].endswith("policies/can_sorting.pt"), listed
actor = app.control.issue("api", "API client {{n}}")
app.control.take(actor)
for cmd in (PolicyCommand.START, PolicyCommand.TRAIN):
    try:
        app.policy(actor, cmd, listed[0] if cmd is PolicyCommand.START else None)
    except StudioError as e:
        print("refused:", e)
assert app.rollouts == {{}} and app.training is None
app.session.recorder.close()
"""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    refusals = [line for line in out.stdout.splitlines() if line.startswith("refused:")]
    assert len(refusals) == 2 and all("pip install -e '.[learn]'" in r for r in refusals), out.stdout
