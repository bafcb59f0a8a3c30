"""A HIL test in Python with lauv_hil_ctl (tools/python/, installed with lauv-hil): start a run,
wait for its devices, add a fault, assert on the replies. It is also README's example (Live
control): `pytest tests/python/` with lauv-hil on PATH, or LAUV_HIL naming the binary."""

import json
import os

import pytest

from lauv_hil_ctl import ControlError, start_run

LAUV_HIL = os.environ.get("LAUV_HIL", "lauv-hil")


@pytest.fixture
def run(tmp_path):
    # The real LAUV's serial devices on ptys in a folder of this test's own: no CAN bus needed.
    arguments = ["--config", "lauv-serial", "--set", "serial.tty_dir={}".format(tmp_path / "tty"), "--duration", "600"]
    with start_run(arguments, run_dir=str(tmp_path / "run"), lauv_hil=LAUV_HIL) as r:
        yield r


def test_a_fault_added_live_is_armed_listed_and_cleared(run):
    ctl = run.client
    devices = ctl.wait_for_devices(["serial/keller", "serial/ahrs", "serial/gps"])
    assert {d["bus"] for d in devices} == {"serial"}

    reply = ctl.add_fault({"name": "keller-drop", "kind": "drop", "target": {"device": "keller"},
                           "params": {"every_nth": 2}, "trigger": {"at_s": 100.0}, "duration_s": 5.0})
    assert len(reply["ids"]) == 1
    listed = {f["id"]: f for f in ctl.faults()["faults"]}
    fault = listed[reply["ids"][0]]
    assert fault["name"] == "keller-drop"
    assert fault["kind"] == "drop"
    assert fault["state"] == "armed"  # its trigger is 100 s from now
    assert fault["origin"].startswith("control socket")

    ctl.clear_fault(reply["ids"][0])
    assert {f["id"]: f for f in ctl.faults()["faults"]}[reply["ids"][0]]["state"] == "cleared"


def test_an_error_reply_raises_naming_what_was_wrong(run):
    with pytest.raises(ControlError) as error:
        run.client.add_fault({"kind": "drop", "target": {"device": "no-such-device"}})
    assert "no-such-device" in str(error.value)
    assert run.client.status()["paused"] is False  # the connection goes on after an error reply


def test_pause_holds_virtual_time_and_the_stop_is_clean(run):
    ctl = run.client
    ctl.wait_for_sim_time(0.5)
    paused_at = ctl.pause()["t_sim_s"]
    assert ctl.status()["t_sim_s"] == paused_at
    ctl.resume()
    ctl.wait_for_sim_time(paused_at + 0.2)
    assert run.stop() == 0  # SIGTERM: logs flushed, summary.json written
    with open(os.path.join(run.run_dir, "summary.json")) as f:
        assert json.load(f)["t_sim_s"] > paused_at
