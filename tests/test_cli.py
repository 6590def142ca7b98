"""The command line is built from the config dataclasses: a setting is declared once."""

import dataclasses

import pytest

from studio.cli import main
from studio.config import ServeConfig, SessionConfig


def test_every_config_field_is_a_serve_option(capsys):
    with pytest.raises(SystemExit):
        main(["serve", "--help"])
    text = capsys.readouterr().out
    for cfg in (SessionConfig, ServeConfig):
        for f in dataclasses.fields(cfg):
            assert f"--{f.name.replace('_', '-')}" in text, f.name


def test_serve_options_reach_the_configs(monkeypatch):
    got = {}
    import studio.server.app as app

    monkeypatch.setattr(app, "serve", lambda session, server: got.update(session=session, server=server))
    assert main(["serve", "--robot", "gr1_gripper", "--width", "320", "--port", "9000", "--lan"]) in (0, None)
    assert got["session"] == SessionConfig(robot="gr1_gripper", width=320)
    assert got["server"] == ServeConfig(port=9000, lan=True)
