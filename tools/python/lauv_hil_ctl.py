"""A client for lauv-hil's control socket (README "Live control"), Python standard library only.

The protocol is JSON lines: one request ``{"cmd": ..., "args": {...}, "id": N}``, one reply
``{"ok": true, "id": N, "result": {...}}`` or ``{"ok": false, "id": N, "error": "..."}``. This
module sends the requests and hands back the results, so a HIL test reads like the session:

    from lauv_hil_ctl import start_run

    with start_run(["--config", "lauv-serial", "--duration", "600"], run_dir="runs/t1", overwrite=True) as run:
        ctl = run.client
        ctl.wait_for_devices(["serial/keller", "serial/ahrs"])
        reply = ctl.add_fault({"kind": "drop", "target": {"device": "keller"},
                               "params": {"every_nth": 2}, "trigger": {"at_s": 1.0}, "duration_s": 5.0})
        assert ctl.faults()["faults"][0]["id"] == reply["ids"][0]

`ControlClient` talks to a running daemon (its socket, its run folder or a loopback TCP port);
`start_run` starts ``lauv-hil run`` too and stops it with SIGTERM (a clean stop: logs flushed,
summary.json written). Installed with lauv-hil (/usr/lib/python3/dist-packages).
"""

import json
import os
import signal
import socket
import subprocess
import time

__all__ = ["ControlClient", "ControlError", "ControlConnectionError", "Run", "start_run", "wait_until"]

DEFAULT_SOCKET = "runs/latest/control.sock"
_MAX_REPLY_BYTES = 16 * 1024 * 1024  # a reply line longer than this is not the daemon's


class ControlError(Exception):
    """The daemon answered with an error reply; ``reply`` is the whole reply object."""

    def __init__(self, command, reply):
        self.command = command
        self.reply = reply
        super().__init__("{}: {}".format(command, reply.get("error", reply)))


class ControlConnectionError(OSError):
    """No daemon at the address, the connection was lost, or no reply came in time."""


def wait_until(condition, timeout_s, what, poll_s=0.05):
    """Calls ``condition()`` until it returns something true and returns that; raises
    TimeoutError naming ``what`` after ``timeout_s`` seconds."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() >= deadline:
            raise TimeoutError("waited {} s for {}".format(timeout_s, what))
        time.sleep(poll_s)


class ControlClient:
    """One connection to a daemon's control socket; requests go one at a time, in order.

    Give one of ``socket_path`` (default runs/latest/control.sock), ``run_dir`` (its
    control.sock) or ``tcp`` ("127.0.0.1:7000"). ``vehicle`` aims every request at one vehicle of
    a world (run --world). ``timeout_s`` bounds each exchange. Use it as a context manager or
    call ``close()``.
    """

    def __init__(self, socket_path=None, run_dir=None, tcp=None, timeout_s=5.0, vehicle=None):
        given = [x for x in (socket_path, run_dir, tcp) if x is not None]
        if len(given) > 1:
            raise ValueError("give only one of socket_path, run_dir and tcp")
        if run_dir is not None:
            socket_path = os.path.join(run_dir, "control.sock")
        if tcp is None and socket_path is None:
            socket_path = DEFAULT_SOCKET
        self.socket_path = socket_path
        self.tcp = tcp
        self.timeout_s = timeout_s
        self.vehicle = vehicle
        self._sock = None
        self._buffer = b""
        self._next_id = 1

    # -- connection ---------------------------------------------------------------------------
    def describe(self):
        return "tcp {}".format(self.tcp) if self.tcp else self.socket_path

    def connect(self):
        if self._sock is not None:
            return
        try:
            if self.tcp:
                host, _, port = self.tcp.rpartition(":")
                if not host or not port.isdigit():
                    raise ValueError("tcp: expected HOST:PORT, got {!r}".format(self.tcp))
                sock = socket.create_connection((host.strip("[]"), int(port)), timeout=self.timeout_s)
            else:
                sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                sock.settimeout(self.timeout_s)
                try:
                    sock.connect(self.socket_path)
                except OSError:
                    sock.close()
                    raise
        except OSError as e:
            raise ControlConnectionError("cannot connect to {}: {}".format(self.describe(), e)) from e
        self._sock = sock
        self._buffer = b""

    def close(self):
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- one exchange --------------------------------------------------------------------------
    def request(self, command, args=None, vehicle=None):
        """Sends one request and returns its reply's ``result``; an error reply raises
        ControlError, a lost connection or no reply in time ControlConnectionError."""
        args = dict(args or {})
        vehicle = vehicle if vehicle is not None else self.vehicle
        if vehicle is not None:
            args["vehicle"] = vehicle
        request_id = self._next_id
        self._next_id += 1
        request = {"cmd": command, "id": request_id}
        if args:
            request["args"] = args
        line = json.dumps(request, ensure_ascii=True, allow_nan=False) + "\n"
        self.connect()
        try:
            self._sock.sendall(line.encode("ascii"))
            reply_line = self._read_line()
        except (OSError, socket.timeout) as e:
            self.close()
            if isinstance(e, ControlConnectionError):
                raise
            raise ControlConnectionError("{}: {}: {}".format(self.describe(), command, e)) from e
        try:
            reply = json.loads(reply_line)
        except ValueError as e:
            raise ControlConnectionError("{}: the reply is not JSON: {!r}".format(self.describe(), reply_line[:200])) from e
        if not isinstance(reply, dict) or not isinstance(reply.get("ok"), bool):
            raise ControlConnectionError("{}: not a control reply: {!r}".format(self.describe(), reply_line[:200]))
        if reply.get("id") != request_id:
            raise ControlConnectionError("{}: the reply's id {!r} is not the request's {}".format(
                self.describe(), reply.get("id"), request_id))
        if not reply["ok"]:
            raise ControlError(command, reply)
        return reply.get("result", {})

    def _read_line(self):
        deadline = time.monotonic() + self.timeout_s
        while b"\n" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ControlConnectionError("{}: no reply within {} s".format(self.describe(), self.timeout_s))
            self._sock.settimeout(left)
            chunk = self._sock.recv(65536)
            if not chunk:
                raise ControlConnectionError("{}: the daemon closed the connection".format(self.describe()))
            self._buffer += chunk
            if len(self._buffer) > _MAX_REPLY_BYTES:
                raise ControlConnectionError("{}: a reply line over {} bytes".format(self.describe(), _MAX_REPLY_BYTES))
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line.decode("utf-8", errors="replace").rstrip("\r")

    # -- the commands --------------------------------------------------------------------------
    def help(self):
        return self.request("help")

    def status(self, vehicle=None):
        return self.request("status", vehicle=vehicle)

    def devices(self, vehicle=None):
        return self.request("devices", vehicle=vehicle)

    def links(self, vehicle=None):
        return self.request("links", vehicle=vehicle)

    def faults(self, vehicle=None):
        return self.request("faults", vehicle=vehicle)

    def timing(self, vehicle=None):
        return self.request("timing", vehicle=vehicle)

    def pause(self):
        return self.request("pause")

    def resume(self):
        return self.request("resume")

    def add_fault(self, fault=None, faults=None, vehicle=None):
        """One fault (a dict in the scenario syntax) or a list of them; trigger times count
        from now. Returns the reply's result (the new faults' ids)."""
        if (fault is None) == (faults is None):
            raise ValueError("give fault or faults")
        args = {"fault": fault} if fault is not None else {"faults": list(faults)}
        return self.request("add-fault", args, vehicle=vehicle)

    def clear_fault(self, fault_id, vehicle=None):
        return self.request("clear-fault", {"id": fault_id}, vehicle=vehicle)

    def clear_all_faults(self, vehicle=None):
        return self.request("clear-fault", {"all": True}, vehicle=vehicle)

    def set(self, key, value, vehicle=None):
        return self.request("set", {"key": key, "value": value}, vehicle=vehicle)

    # -- waiting for facts ---------------------------------------------------------------------
    def wait_for_devices(self, ids=None, state=None, timeout_s=30.0, vehicle=None):
        """Waits until every device id in ``ids`` (all of the run's when None) is listed, and, with
        ``state`` ("operational" for CAN twins, "answering" for serial ones), in that state.
        Returns the devices list."""
        def ready():
            listed = {d["id"]: d for d in self.devices(vehicle=vehicle)["devices"]}
            wanted = listed.keys() if ids is None else ids
            if not all(i in listed and (state is None or listed[i]["state"] == state) for i in wanted):
                return None
            return list(listed.values())
        what = "devices {} {}".format(list(ids) if ids is not None else "(all)", state or "listed")
        return wait_until(ready, timeout_s, what)

    def wait_for_sim_time(self, t_s, timeout_s=60.0, vehicle=None):
        """Waits until the run's virtual time reaches ``t_s``; returns the status."""
        def reached():
            s = self.status(vehicle=vehicle)
            return s if s.get("t_sim_s", 0.0) >= t_s else None
        return wait_until(reached, timeout_s, "virtual time {} s".format(t_s))


class Run:
    """A ``lauv-hil run`` started by start_run: ``process``, ``run_dir``, ``client``."""

    def __init__(self, process, run_dir, client):
        self.process = process
        self.run_dir = run_dir
        self.client = client

    def stop(self, timeout_s=30.0):
        """SIGTERM (a clean stop), then waits; returns the exit status (0: stopped cleanly)."""
        self.client.close()
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            return self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            raise

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


def start_run(arguments, run_dir, lauv_hil="lauv-hil", timeout_s=30.0, stderr=None, overwrite=False, **client_options):
    """Starts ``lauv-hil run ARGUMENTS --log-dir RUN_DIR --quiet`` and waits until its control
    socket answers ``status``. Returns a Run (a context manager that stops it). A daemon that
    exits before answering raises RuntimeError with its exit status. overwrite=True passes
    ``--overwrite``: RUN_DIR may hold an earlier run, whose logs are replaced."""
    command = [lauv_hil, "run", *arguments, "--log-dir", run_dir, "--quiet"] + (["--overwrite"] if overwrite else [])
    process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stderr=stderr)
    client = ControlClient(run_dir=run_dir, **client_options)

    def answering():
        if process.poll() is not None:
            raise RuntimeError("{} exited with status {} before its control socket answered".format(
                " ".join(command), process.returncode))
        try:
            client.status()
            return True
        except ControlConnectionError:
            client.close()
            return False
    try:
        wait_until(answering, timeout_s, "{}/control.sock to answer".format(run_dir))
    except BaseException:
        if process.poll() is None:
            process.kill()
            process.wait()
        raise
    return Run(process, run_dir, client)
