"""The ``skisnow`` commands (and Python examples) of the doc examples without an interpreter start each.

``python command_server.py SOCKET`` imports what the commands use (numpy, scipy,
matplotlib, Exudyn, the packages of the checkout), prints ``ready`` and listens on
the Unix socket SOCKET.  The ``skisnow`` on a shell example's PATH (:data:`CLIENT`)
sends its arguments, working directory and environment (JSON) with its standard
streams (file descriptors); a forked child of this server takes them over, runs
``skisnow.cli.main`` as ``python -m skisnow`` would (argparse's exit codes, a
traceback and exit 1 for a crash) and sends back the exit code.  Every command runs
in its own child of a fresh interpreter: nothing one command does reaches the next.
Without the server (or when it cannot fork: threads) the client is ``python -m skisnow``.
The same client in mode "python" runs a Python example's script as :data:`RUN` would
(for a test process that cannot fork itself).
"""
from __future__ import annotations

import importlib
import json
import os
import select
import signal
import socket
import sys
import threading
import traceback

#: Imported once by the server so that the children share them (an optimization only).
WARM = ("numpy", "scipy.optimize", "scipy.interpolate", "scipy.integrate", "matplotlib.pyplot", "exudyn",
        "analysis.cases", "analysis.diagnosis", "analysis.dlt", "analysis.studies", "exudyn_models.solvers",
        "exudyn_models.turn", "skisnow.cli")

#: How a new interpreter runs a Python example: ``python -c RUN SCRIPT NAME`` (NAME: the document).
RUN = ("import sys; path, name = sys.argv[1:3]; sys.argv = [name]; "
       "exec(compile(open(path, encoding='utf-8').read(), name, 'exec'), {'__name__': '__main__'})")

#: The client (the text of an executable script; format with ``python`` and ``mode``): mode
#: "skisnow" is the ``skisnow`` command, mode "python" runs ``CLIENT SCRIPT NAME`` as :data:`RUN` does.
CLIENT = '''import os, socket, sys
address, mode = os.environ.get("SKISNOW_DOC_SERVER"), {mode!r}
if address:
    import json
    request = dict(argv=sys.argv[1:], cwd=os.getcwd(), env=dict(os.environ), mode=mode)
    request = json.dumps(request).encode()
    try:
        conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        conn.connect(address)
    except OSError:
        address = None
if not address:
    command = ["-m", "skisnow"] if mode == "skisnow" else ["-c", {run!r}]
    os.execv({python!r}, [{python!r}, *command, *sys.argv[1:]])
socket.send_fds(conn, [len(request).to_bytes(8, "big") + request], [0, 1, 2])
status = conn.recv(16)
sys.exit(int(status) if status else 1)
'''


def _receive(conn: socket.socket) -> tuple[dict, list[int]]:
    data, fds, _, _ = socket.recv_fds(conn, 1 << 20, 3)
    while len(data) < 8 or len(data) < 8 + int.from_bytes(data[:8], "big"):
        more = conn.recv(1 << 20)
        if not more:
            raise ConnectionError("the skisnow client hung up")
        data += more
    return json.loads(data[8:8 + int.from_bytes(data[:8], "big")]), fds


def _run(request: dict, fds: list[int], conn: socket.socket) -> None:
    """In the forked child: become the command, report its exit code, never return."""
    code = 1
    try:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        for target, fd in enumerate(fds):
            os.dup2(fd, target)
            os.close(fd)
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        sys.stdin, sys.stdout, sys.stderr = open(0, closefd=False), open(1, "w", closefd=False), open(2, "w", closefd=False)
        if request["mode"] == "python":   # as RUN does
            path, name = request["argv"][:2]
            sys.argv = [name]
            exec(compile(open(path, encoding="utf-8").read(), name, "exec"), {"__name__": "__main__"})
            code = 0
        else:
            sys.argv = ["skisnow", *request["argv"]]
            sys.path.insert(0, os.getcwd())   # as python -m puts the working directory first
            from skisnow.cli import main
            code = main(request["argv"])
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            code = exc.code or 0
        else:
            print(exc.code, file=sys.stderr)
    except BaseException:
        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except BaseException:
                pass
        try:
            conn.sendall(str(int(code or 0)).encode())
        finally:
            os._exit(int(code or 0))


def serve(address: str) -> None:
    for name in WARM:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    if threading.active_count() > 1:   # forking a process with threads can deadlock the child
        print("threads: not serving", flush=True)
        return
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(address)
    listener.listen(16)
    print("ready", flush=True)
    parent = os.getppid()
    try:
        while os.getppid() == parent:   # the test process ended without stopping us: stop
            ready, _, _ = select.select([listener], [], [], 0.5)
            while True:   # reap the finished commands (their CPU time counts for the caller)
                try:
                    pid, _ = os.waitpid(-1, os.WNOHANG)
                except ChildProcessError:
                    break
                if pid == 0:
                    break
            if not ready:
                continue
            conn, _ = listener.accept()
            try:
                request, fds = _receive(conn)
            except (OSError, ValueError):
                conn.close()
                continue
            sys.stdout.flush()
            sys.stderr.flush()
            if os.fork() == 0:
                listener.close()
                _run(request, fds, conn)
            for fd in fds:
                os.close(fd)
            conn.close()
    finally:
        listener.close()
        while True:
            try:
                os.waitpid(-1, 0)
            except ChildProcessError:
                break


if __name__ == "__main__":
    serve(sys.argv[1])
