"""MAVProxy, a real ground station, driven headless: commands on stdin, output collected."""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import sys
import threading
import time


class MavProxy:
    """MAVProxy with commands on stdin and its output collected line by line."""

    def __init__(self, port: int, extra: list[str] | None = None, master: str | None = None) -> None:
        exe = shutil.which("mavproxy.py")
        cmd = [exe] if exe else [sys.executable, "-m", "MAVProxy.mavproxy"]
        cmd += [f"--master={master or f'udpin:127.0.0.1:{port}'}", "--no-state",
                "--default-modules=link,mode,cmdlong,arm,wp,param,signing", *(extra or [])]
        env = dict(os.environ, HOME=os.environ.get("HOME", "/tmp"))
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, bufsize=1, env=env)
        self.lines: queue.Queue[str] = queue.Queue()
        self.log: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def expect(self, text: str, timeout_s: float = 15.0) -> str:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                continue
            self.log.append(line)
            if text in line:
                return line
        raise AssertionError(f"MAVProxy never printed {text!r}; last lines:\n" + "\n".join(self.log[-25:]))

    def close(self) -> None:
        try:
            self.send("exit")
        except (BrokenPipeError, OSError):
            pass
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
