"""The policy panel: it lists the checkpoints, one click starts a rollout that drives the robot
(neck included), and stop hands the robot back."""

from __future__ import annotations

import json
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tests.browser.conftest import ARTIFACTS, Server, open_page, start_server, stop_server
from tests.browser.test_ui import take_control

torch = pytest.importorskip("torch")
pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def policy_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    from studio.policy.act import ACT
    from studio.policy.checkpoint import save_checkpoint
    from studio.policy.config import PolicyConfig
    from studio.robot import load_robot

    root = tmp_path_factory.mktemp("pol")
    spec = load_robot("h1_inspire")
    model = ACT(PolicyConfig.tiny(chunk=8), spec.nu)
    home = np.asarray(spec.home, float)
    target = home.copy()
    target[spec.indices("neck")[0]] += 0.3  # the policy turns the head left
    with torch.no_grad():
        model.action_head.weight.zero_()
        model.action_head.bias.zero_()
    model.set_stats(home, np.ones(spec.nu), target, np.ones(spec.nu))
    save_checkpoint(
        root / "policies" / "demo" / "last.pt", model, {"action_names": list(spec.action_names), "fps": 15}
    )
    s = start_server("--policies", str(root / "policies"), "--dataset", str(root / "ds"))
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    yield s
    stop_server(s)


def _post(server: Server, path: str, body: dict) -> dict:
    req = urllib.request.Request(
        server.url + path, json.dumps(body).encode(), {"Content-Type": "application/json"}, method="POST"
    )
    with urllib.request.urlopen(req, timeout=20) as r:
        return json.loads(r.read())


SHIPPED = Path(__file__).resolve().parents[2] / "robots" / "h1_inspire" / "policies" / "can_sorting.pt"


def test_a_fresh_studio_lists_the_shipped_policy_and_one_click_runs_it(server, browser):
    """A fresh ``studio serve`` (the default robot and scene, no policies folder): the Policy
    panel lists the policy the H1 ships for can sorting, and Start makes the arm move."""
    st = server.get("api/policy")
    assert st["checkpoints"] and Path(st["checkpoints"][0]) == SHIPPED, st["checkpoints"]
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        before = server.get("api/state")["joints"]
        page.get_by_text("Policy", exact=True).first.click()  # open the folder
        page.get_by_role("button", name="Start policy").dispatch_event("click")
        server.wait(
            lambda: (
                (r := server.get("api/policy")["rollout"]) and r["state"] == "running" and r["steps"] > 10
            ),
            timeout=60,
            what="the shipped policy to step",
        )

        def moved() -> float:
            now = server.get("api/state")["joints"]
            return max(abs(now[n] - before[n]) for n in before if "shoulder" in n or "elbow" in n)

        server.wait(lambda: moved() > 0.05, timeout=60, what="the policy to move the arms")
        page.get_by_text("policy drives").first.wait_for(timeout=10000)
        page.get_by_role("button", name="Stop policy").dispatch_event("click")
        server.wait(lambda: server.get("api/policy")["rollout"]["state"] == "stopped", what="stopped")
    finally:
        ctx.close()


def test_policy_panel_starts_a_rollout_that_turns_the_head(policy_server, browser):
    st = policy_server.get("api/policy")
    # the policy the robot ships first, then the policies folder's
    assert [Path(c) for c in st["checkpoints"][:1]] == [SHIPPED]
    assert len(st["checkpoints"]) == 2 and st["checkpoints"][1].endswith("demo/last.pt")
    ctx, page = open_page(browser, policy_server.url)
    try:
        take_control(page)
        yaw0 = next(iter(policy_server.get("api/state")["neck"].values()))
        page.get_by_text("Policy", exact=True).first.click()  # open the folder
        page.get_by_label("Checkpoint").dispatch_event("click")
        page.get_by_role("option", name=st["checkpoints"][1]).dispatch_event("click")
        page.get_by_role("button", name="Start policy").click()
        policy_server.wait(
            lambda: (
                (r := policy_server.get("api/policy")["rollout"])
                and r["state"] == "running"
                and r["steps"] > 5
            ),
            timeout=30,
            what="the rollout to step",
        )
        policy_server.wait(
            lambda: next(iter(policy_server.get("api/state")["neck"].values())) > yaw0 + 0.2,
            timeout=20,
            what="the head to turn left",
        )
        status = page.get_by_text("policy drives").first
        status.wait_for(timeout=10000)
        status.scroll_into_view_if_needed()
        time.sleep(0.5)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "policy_panel.png"))
        page.get_by_role("button", name="Stop policy").click()
        policy_server.wait(
            lambda: policy_server.get("api/policy")["rollout"]["state"] == "stopped", what="stopped"
        )
        # a bad command is refused with a clear error
        with pytest.raises(urllib.error.HTTPError) as e:
            _post(policy_server, "api/policy", {"cmd": "fly"})
        assert e.value.code == 400
    finally:
        ctx.close()
