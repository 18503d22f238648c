"""rfsg demo plays each shipped agent at the evaluation settings chosen for it on val (DEMO_SETTINGS)."""

import json

from rfsg.eval.demo import DEMO_CHECKPOINTS, DEMO_SETTINGS
from tests.eval.conftest import write_random_checkpoint


def test_settings_name_shipped_agents_only():
    stems = {p.rsplit("/", 1)[1].removesuffix(".pt") for p in DEMO_CHECKPOINTS}
    assert set(DEMO_SETTINGS) <= stems
    assert all(set(v) <= {"sample_moves", "stop_threshold"} for v in DEMO_SETTINGS.values())


def test_a_checkpoint_named_as_a_shipped_agent_plays_at_its_settings(tmp_path, capsys, random_checkpoint):
    from rfsg.cli import main

    # a random policy with the STOP switch, saved under the shipped RFSG agent's name
    named = write_random_checkpoint(tmp_path / "rfsg_ppo_64_v3.pt", ["eval.max_steps=40", "model.stop_switch=true",
                                                                          "model.supervision=true"])
    out = tmp_path / "out"
    assert main(["demo", "--episodes", "1", "--out", str(out), "--checkpoint", str(named),
                 "--checkpoint", str(random_checkpoint)]) == 0
    table = capsys.readouterr().out.split("all agents")[1]
    assert "rfsg_ppo_64_v3, sampled moves" in table and "random, sampled" not in table
    chosen, plain = (json.loads((out / a / "summary.json").read_text())["settings"] for a in ("policy", "policy1"))
    assert chosen["sample_moves"] is True and chosen["stop_threshold"] == 0.5
    assert plain["sample_moves"] is False
