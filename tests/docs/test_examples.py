"""Every example in README.md and docs/*.md runs, copied from the text itself.

The fenced blocks marked ```sh, ```bash, ```shell or ```console (shell) and
```python are extracted from the documents and run against the bundled data,
one test per block, with the id ``file:line`` of its opening fence.  The
convention (docs/contributing.md, "Examples in the docs"):

* ``<!-- not run: REASON -->`` on the line just before a block: the block is not
  run (reported as skipped with REASON).  For installs, hosts CI has not got, ...
* ``<!-- file: NAME -->`` just before a block of any language: its text is written
  to NAME in the document's working directory, for the blocks after it.
* other blocks (```text, ```toml, ```json, unmarked) are not examples.

Each document gets its own temporary working directory holding a copy of every
bundled ``data`` folder of the checkout at its relative path
(``tests/data/material/penetration.csv`` resolves as in the checkout), and its
blocks run there in order, so a later block may use what an earlier one wrote.
Shell blocks run in bash (``set -eo pipefail``) with ``skisnow`` and ``python``
on PATH meaning this interpreter with the checkout importable; in ```console
blocks only the ``$ `` lines are commands.  A ``skisnow`` command of a shell block
runs in a forked child of one server interpreter that imported numpy, scipy, Exudyn
and the checkout once (tests/docs/command_server.py: ``skisnow.cli.main`` with the
command's arguments, working directory, environment and standard streams), so it
pays no interpreter start and imports; without the server it is ``python -m skisnow``.  Python blocks run in this process
in a forked child of the test process, in a fresh namespace (tracebacks show the
document's line numbers), so what an example registers does not leak into other tests.
"""
from __future__ import annotations

import os
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import pytest

import command_server

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = {"sh", "bash", "shell", "console"}
PYTHON = {"python", "py", "python3"}
TIMEOUT = 300   # s per block: a hung example fails instead of stalling CI

FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")
MARKER = re.compile(r"^\s*<!--\s*(?P<kind>not run|file)\s*:?\s*(?P<value>.*?)\s*-->\s*$")


@dataclass
class Block:
    document: Path
    line: int             # 1-based line of the opening fence
    language: str
    text: str
    not_run: str | None   # the reason, when marked
    file: str | None      # the file name, when marked

    @property
    def id(self) -> str:
        name = self.document.relative_to(ROOT).as_posix() if self.document.is_relative_to(ROOT) else self.document.name
        return f"{name}:{self.line}"

    @property
    def runs(self) -> bool:
        return self.not_run is None and self.file is None and self.language in SHELL | PYTHON


def blocks_of(document: Path) -> list[Block]:
    """The fenced blocks of a Markdown document, with the marker on the line before each."""
    lines = document.read_text(encoding="utf-8").splitlines()
    blocks, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, indent = m["fence"], len(m["indent"])
        j = i + 1
        while j < len(lines) and not lines[j].strip().startswith(fence[0] * len(fence)):
            j += 1
        body = textwrap.dedent("\n".join(line[indent:] if line[:indent].isspace() else line
                                         for line in lines[i + 1:j]))
        k = i - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        marker = MARKER.match(lines[k]) if k >= 0 else None
        info = m["info"].strip().split()
        blocks.append(Block(document, i + 1, info[0].lower() if info else "", body + "\n",
                            marker["value"] if marker and marker["kind"] == "not run" else None,
                            marker["value"] if marker and marker["kind"] == "file" else None))
        i = j + 1
    return blocks


ALL = [b for d in DOCUMENTS for b in blocks_of(d)]
EXAMPLES = [b for b in ALL if b.language in SHELL | PYTHON or b.file is not None]


def _data_folders(folder: Path = ROOT) -> list[Path]:
    """Relative paths of the bundled ``data`` folders (not inside another one, nor hidden)."""
    found = []
    for child in sorted(folder.iterdir()):
        if not child.is_dir() or child.name.startswith((".", "__")) or child.name in {"skisnow-output", "build"}:
            continue
        found += [child.relative_to(ROOT)] if child.name == "data" else _data_folders(child)
    return found


DATA_FOLDERS = _data_folders()


class Workspace:
    """A document's working directory and how far its blocks have run."""

    def __init__(self, root: Path, document: Path, server=lambda: None):
        name = document.relative_to(ROOT).as_posix() if document.is_relative_to(ROOT) else document.name
        self.path = root / name.replace("/", "__")
        self.path.mkdir()
        for rel in DATA_FOLDERS:
            shutil.copytree(ROOT / rel, self.path / rel, ignore=shutil.ignore_patterns("__pycache__"))
        self.bin = root / "bin"
        self.server = server   # () -> the address of the command server (None: python -m skisnow)
        self.done: set[int] = set()


#: Imported once here so that the forked children share them (an optimization only: a
#: block imports what it needs itself).
WARM = ("numpy", "scipy.optimize", "scipy.interpolate", "matplotlib.pyplot", "exudyn", "analysis.cases",
        "analysis.diagnosis", "analysis.studies", "exudyn_models.solvers", "exudyn_models.turn")


@pytest.fixture(scope="session")
def workspaces(tmp_path_factory):
    import importlib
    for name in WARM:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    root = tmp_path_factory.mktemp("doc-examples")
    bin_ = root / "bin"
    bin_.mkdir()
    for name, command in (("python", f'exec "{sys.executable}" "$@"'), ("python3", f'exec "{sys.executable}" "$@"')):
        (bin_ / name).write_text(f"#!/bin/sh\n{command}\n")
        (bin_ / name).chmod(0o755)
    for name, mode in (("skisnow", "skisnow"), ("doc-python", "python")):
        client = command_server.CLIENT.format(python=sys.executable, mode=mode, run=command_server.RUN)
        (bin_ / name).write_text(f"#!{sys.executable} -SE\n{client}")
        (bin_ / name).chmod(0o755)
    started: list = []

    def server() -> str | None:
        """The command server's address, started with the first shell block that needs it."""
        if not started:
            started.append(_start_command_server(root))
        return None if started[0] is None else started[0].address
    spaces: dict[Path, Workspace] = {}

    def get(document: Path) -> Workspace:
        if document not in spaces:
            spaces[document] = Workspace(root, document, server)
        return spaces[document]
    yield get
    if started and started[0] is not None:
        started[0].terminate()
        started[0].wait(30)
        started[0].stdout.close()
        shutil.rmtree(started[0].folder, ignore_errors=True)


def _start_command_server(root: Path) -> subprocess.Popen | None:
    """The server of the shell blocks' ``skisnow`` commands (tests/docs/command_server.py), ready."""
    if not hasattr(os, "fork") or not hasattr(socket, "send_fds"):
        return None
    folder = tempfile.mkdtemp(prefix="skisnow-doc-", dir="/tmp")   # short: Unix socket paths are limited
    address = os.path.join(folder, "socket")
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p))
    proc = subprocess.Popen([sys.executable, command_server.__file__, address], cwd=root, env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, text=True)
    if proc.stdout.readline().strip() != "ready":
        proc.wait(60)
        shutil.rmtree(folder, ignore_errors=True)
        return None
    proc.address = address
    proc.folder = folder
    return proc


def shell_script(block: Block) -> str:
    if block.language != "console":
        return block.text
    commands, continued = [], False
    for line in block.text.splitlines():
        if continued or line.startswith("$ "):
            commands.append(line if continued else line[2:])
            continued = line.rstrip().endswith("\\")
    return "\n".join(commands) + "\n"


def run_block(block: Block, space: Workspace) -> None:
    if block.file is not None:
        target = (space.path / block.file).resolve()
        assert target.is_relative_to(space.path.resolve()), f"{block.id}: file {block.file!r} leaves the working directory"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(block.text, encoding="utf-8")
    elif block.language in SHELL:
        run_shell(block, space)
    else:
        run_python(block, space)


def run_shell(block: Block, space: Workspace) -> None:
    env = dict(os.environ, PATH=f"{space.bin}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p))
    env.pop("SKISNOW_DOC_SERVER", None)
    address = space.server() if re.search(r"\bskisnow(?![-\w.])", block.text) else None
    if address is not None:
        env["SKISNOW_DOC_SERVER"] = address
    proc = subprocess.run(["bash", "-c", "set -eo pipefail\n" + shell_script(block)], cwd=space.path, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, (f"{block.id}: exit code {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}"
                                  f"\n--- stderr\n{proc.stderr[-3000:]}")


def run_python(block: Block, space: Workspace) -> None:
    """Run a Python block in a forked child of this process: a fresh namespace and registries
    (an example that registers an effect or a model leaves this process as it was), the
    already imported modules without the import time of a new interpreter.  A process with
    threads is not forked (the child could deadlock): a child of the command server
    (tests/docs/command_server.py), or without it a new interpreter, runs the block."""
    code = compile("\n" * (block.line) + block.text, str(block.document), "exec")   # the document's line numbers
    # forking a process that runs threads (a Dask client or tqdm's monitor left by an earlier test)
    # can deadlock the child: then, as without fork, a fresh interpreter runs the block
    if not hasattr(os, "fork") or threading.active_count() > 1:
        script = space.bin.parent / f"{space.path.name}_{block.line}.py"
        script.write_text("\n" * block.line + block.text, encoding="utf-8")
        env = dict(os.environ, MPLBACKEND="Agg",
                   PYTHONPATH=os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p))
        env.pop("SKISNOW_DOC_SERVER", None)
        address = space.server()   # a forked child of the command server, else a new interpreter
        if address is not None:
            env["SKISNOW_DOC_SERVER"] = address
        proc = subprocess.run([str(space.bin / "doc-python"), str(script), str(block.document)], cwd=space.path,
                              env=env, capture_output=True, text=True, timeout=TIMEOUT)
        assert proc.returncode == 0, (f"{block.id}: the example failed (exit code {proc.returncode})\n"
                                      f"{proc.stderr[-5000:]}")
        return
    read, write = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:                                    # the child: run, report, never return
        os.close(read)
        status = 0
        try:
            os.chdir(space.path)
            sys.argv = [str(block.document)]
            exec(code, {"__name__": "__main__", "__file__": str(space.path / "example.py")})
        except SystemExit as exc:
            status = 0 if exc.code in (None, 0) else 1
        except BaseException:
            os.write(write, traceback.format_exc()[-8000:].encode())
            status = 1
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(status)
    os.close(write)
    report, deadline = b"", time.monotonic() + TIMEOUT
    with os.fdopen(read, "rb") as pipe:
        while True:
            ready, _, _ = select.select([pipe], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                pytest.fail(f"{block.id}: still running after {TIMEOUT} s")
            chunk = os.read(pipe.fileno(), 65536)
            if not chunk:
                break
            report += chunk
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, f"{block.id}: the example failed\n{report.decode(errors='replace')}"


def _param(block: Block):
    marks = [pytest.mark.skip(reason=f"not run: {block.not_run}")] if block.not_run is not None else []
    return pytest.param(block, id=block.id, marks=marks)


@pytest.mark.parametrize("block", [_param(b) for b in EXAMPLES])
def test_documented_example_runs(block, workspaces):
    space = workspaces(block.document)
    for earlier in EXAMPLES:    # what this block may need from the blocks before it
        if earlier.document == block.document and earlier.line < block.line and earlier.line not in space.done:
            space.done.add(earlier.line)
            if earlier.runs or earlier.file is not None:
                run_block(earlier, space)
    space.done.add(block.line)
    run_block(block, space)


def test_markers_say_why_and_stand_before_a_block():
    """A ``not run`` marker needs its reason; every marker stands just before a block."""
    for document in DOCUMENTS:
        lines = document.read_text(encoding="utf-8").splitlines()
        fences = {b.line for b in blocks_of(document)}
        for n, line in enumerate(lines, 1):
            m = MARKER.match(line)
            if not m:
                continue
            where = f"{document.relative_to(ROOT)}:{n}"
            assert m["value"], f"{where}: the marker needs a reason or file name: <!-- not run: why -->"
            following = next((k for k in range(n + 1, len(lines) + 1) if lines[k - 1].strip()), None)
            assert following in fences, f"{where}: the marker must stand just before a fenced block"


def test_the_extractor_finds_every_kind_of_block(tmp_path):
    """The extractor itself, on a document with every case (so a change to it can fail)."""
    doc = tmp_path / "doc.md"
    doc.write_text("text\n\n```bash\necho a\n```\n\n<!-- not run: needs a cluster -->\n```sh\nexit 1\n```\n"
                   "<!-- file: SPEC.toml -->\n```toml\n[sweep]\n```\n\n1. item\n\n   ```python\n   x = 1\n   ```\n"
                   "```console\n$ echo b \\\n  c\nb c\n```\n~~~text\nnot run\n~~~\n", encoding="utf-8")
    got = blocks_of(doc)
    assert [(b.line, b.language, b.not_run, b.file) for b in got] == [
        (3, "bash", None, None), (8, "sh", "needs a cluster", None), (12, "toml", None, "SPEC.toml"),
        (18, "python", None, None), (21, "console", None, None), (26, "text", None, None)]
    assert got[3].text == "x = 1\n"
    assert shell_script(got[4]) == "echo b \\\n  c\n"
    assert [b.runs for b in got] == [True, False, False, True, True, False]


def test_a_failing_example_fails_and_names_its_line(tmp_path, workspaces):
    """The runner's failure path: Python with the document's line in the traceback, shell by exit code;
    a registry changed by an example stays as it was in this process."""
    doc = tmp_path / "bad.md"
    doc.write_text("# bad\n\n```python\nimport os\nos.environ['SKISNOW_DOC_TEST'] = '1'\nraise ValueError('boom')\n```\n\n"
                   "```bash\necho ok\nfalse\necho never\n```\n", encoding="utf-8")
    python, shell = blocks_of(doc)
    space = workspaces(doc)
    with pytest.raises(AssertionError, match=r'(?s)bad.md:3: the example failed.*bad.md", line 6.*boom'):
        run_block(python, space)
    assert "SKISNOW_DOC_TEST" not in os.environ
    with pytest.raises(AssertionError, match=r"bad.md:9: exit code 1"):
        run_block(shell, space)


def test_skisnow_commands_of_shell_blocks_run_as_in_a_new_process(tmp_path, workspaces):
    """The command server's paths: output and working directory of the command, argparse's exit
    code, a one-line error with exit code 2, and the environment of the block."""
    from skisnow import __version__
    doc = tmp_path / "cli.md"
    doc.write_text("```bash\nmkdir sub && cd sub && SKISNOW_DOC_X=1 skisnow --version > version.txt\n```\n\n"
                   "```bash\nskisnow no-such-command\n```\n\n```bash\nskisnow friction fit no/such/case\n```\n",
                   encoding="utf-8")
    good, usage, error = blocks_of(doc)
    space = workspaces(doc)
    assert space.server() is not None or not hasattr(os, "fork")   # the commands below use the server
    run_block(good, space)
    assert __version__ in (space.path / "sub" / "version.txt").read_text()
    with pytest.raises(AssertionError, match=r"(?s)cli.md:5: exit code 2.*invalid choice"):
        run_block(usage, space)
    with pytest.raises(AssertionError, match=r"(?s)cli.md:9: exit code 2.*skisnow: error: .*no/such/case"):
        run_block(error, space)
    assert "SKISNOW_DOC_X" not in os.environ


def test_with_threads_python_blocks_run_in_the_command_server(tmp_path, workspaces):
    """A process with threads does not fork itself: the command server's child runs the block,
    with the document's line numbers in a traceback."""
    doc = tmp_path / "threads.md"
    doc.write_text("```python\nimport os\nopen('pid.txt', 'w').write(str(os.getpid()))\n```\n\n"
                   "```python\nraise ValueError('boom')\n```\n", encoding="utf-8")
    good, bad = blocks_of(doc)
    space = workspaces(doc)
    assert space.server() is not None or not hasattr(os, "fork")
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        run_block(good, space)
        with pytest.raises(AssertionError, match=r'(?s)threads.md:6: the example failed.*threads.md", line 7.*boom'):
            run_block(bad, space)
    finally:
        stop.set()
        thread.join()
    assert int((space.path / "pid.txt").read_text()) != os.getpid()
