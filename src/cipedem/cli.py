"""The ``cipedem`` command: run a case, list the cases, plot a run's output.

    cipedem cases                              the cases and what each one is
    cipedem run NAME [-n RANKS] [options]      run cases/NAME.py on RANKS MPI ranks
    cipedem plot DIR [--times T ...] [--vectors] [--pressure] [--animate] [--no-sensors]

``cipedem run`` does what ``run/case`` does after its set-up: it takes the environment from
``run/env.sh`` (PETSC_DIR, H5PY_ALWAYS_USE_MPI, Open MPI's root and oversubscription
variables, the venv first on PATH), so it works from a shell that has not sourced it, and
runs ``mpiexec -n RANKS python cases/NAME.py [options]`` in the checkout; the case's options
(``--cells 80``, PETSc's ``-pressure_ksp_rtol 1e-10``) pass through.  Run ``run/setup.sh``
once first (it installs this command).  ``cipedem plot`` is :func:`cipedem.plot.plot_run`.

Installed as a console script (``[project.scripts]`` in pyproject.toml); also
``python -m cipedem.cli``.  Nothing here imports PETSc, MPI or a case: the cases' one-line
descriptions are read from their docstrings without importing them.
"""
from __future__ import annotations

import argparse
import ast
import glob
import os
import re
import subprocess
import sys
from typing import Dict, List, Optional, Tuple


def checkout_root() -> Optional[str]:
    """The source checkout this package runs from (the folder with cases/ and run/), or the
    current folder if it is one; None outside a checkout."""
    here = os.path.dirname(os.path.abspath(__file__))
    for cand in (os.path.normpath(os.path.join(here, "..", "..")), os.getcwd()):
        if os.path.isdir(os.path.join(cand, "cases")) and os.path.isfile(os.path.join(cand, "run", "env.sh")):
            return cand
    return None


def cases(root: Optional[str] = None) -> List[Tuple[str, str]]:
    """``[(name, first line of its docstring)]`` of ``cases/*.py`` (parsed, not imported)."""
    root = root or checkout_root()
    if root is None:
        return []
    out = []
    for path in sorted(glob.glob(os.path.join(root, "cases", "*.py"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if name.startswith("_"):
            continue
        try:
            with open(path, encoding="utf-8") as fh:
                doc = ast.get_docstring(ast.parse(fh.read(), filename=path)) or ""
        except (OSError, SyntaxError, ValueError):
            doc = ""
        out.append((name, doc.strip().splitlines()[0] if doc.strip() else "(no description)"))
    return out


def case_environment(root: str, base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """``base`` (default: this process's environment) after sourcing ``run/env.sh``: the one
    place that knows the variables, so this cannot drift from run/case."""
    env_sh = os.path.join(root, "run", "env.sh")
    proc = subprocess.run(["bash", "-c", 'source "$1" && env -0', "cipedem", env_sh], capture_output=True,
                          env=dict(os.environ if base is None else base), check=True)
    pairs = (item.split(b"=", 1) for item in proc.stdout.split(b"\0") if b"=" in item)
    return {k.decode(): v.decode() for k, v in pairs}


def _cases_text(root):
    rows = cases(root)
    if not rows:
        return "cases: none found (cipedem run and cipedem cases need a source checkout)"
    w = max(len(n) for n, _ in rows)
    return "cases (cases/NAME.py):\n" + "\n".join(f"  {n.ljust(w)}  {d}" for n, d in rows)


def _parser(root):
    p = _Parser(
        prog="cipedem", formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False,
        description="CIP-EDEM fluid-structure interaction with free surfaces: run a case, list the cases, "
                    "plot a run's output.",
        epilog=_cases_text(root) + "\n\nexamples:\n  cipedem run dam_break -n 2 --cells 80\n"
               "  cipedem plot out/dam_break --times 0.1 0.2 --vectors --animate")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.add_parser("cases", help="list the cases with their one-line descriptions", allow_abbrev=False)
    r = sub.add_parser("run", help="run cases/NAME.py on N MPI ranks (options pass through to the case)",
                       description="Run a case under mpiexec with run/env.sh's environment.  Options after "
                                   "NAME that this command does not know go to the case and to PETSc.",
                       epilog=_cases_text(root), formatter_class=argparse.RawDescriptionHelpFormatter,
                       allow_abbrev=False)
    r.add_argument("name", metavar="NAME", help="case name (cases/NAME.py)")
    r.add_argument("-n", "--ranks", type=int, default=1, help="MPI ranks (default 1)")
    g = sub.add_parser("plot", help="PNG frames, sensor plots and an animation of a run's output folder",
                       description="Turn a run's output folder into PNG frames (at chosen times; default every "
                                   "record), a strip of six of them (NAME_strip.png), time-series plots of its "
                                   "sensors and optionally an animation, "
                                   "without re-running it.  They go into DIR/plots/ (the case's own frames "
                                   "in DIR stay as they are) unless --overwrite is given.", allow_abbrev=False)
    g.add_argument("dir", metavar="DIR", help="the run's output folder (holds NAME.h5 and the sensor CSVs)")
    g.add_argument("--times", type=float, nargs="+", default=None, help="times (s) of the frames (nearest records)")
    g.add_argument("--vectors", action="store_true", help="velocity arrows (in the liquid) on the frames")
    g.add_argument("--pressure", action="store_true", help="also frames of the pressure (NAME_p_t*.png)")
    g.add_argument("--animate", action="store_true",
                   help="an animation NAME.gif (Pillow) or NAME.mp4 (ffmpeg) of the records")
    g.add_argument("--no-sensors", action="store_true", help="no time-series plots of the sensor CSVs")
    g.add_argument("--overwrite", action="store_true",
                   help="write into DIR itself, replacing the case's frames and plots of the same names")
    return p


class _Parser(argparse.ArgumentParser):
    """Errors in one line, with the closest match for a misspelt command or option (the
    usage text would bury it; ``--help`` has it)."""

    def error(self, message):
        from .suggest import hint
        m = re.match(r"unrecognized arguments: (\S+)", message) or \
            re.match(r"argument COMMAND: invalid choice: '([^']*)'", message)
        if m:
            if message.startswith("unrecognized"):
                # the sub-commands' options too: argparse reports a sub-command's unknown
                # option from the top parser
                subs = [q for a in self._actions if isinstance(a, argparse._SubParsersAction)
                        for q in a.choices.values()]
                known = [s for q in (self, *subs) for a in q._actions for s in a.option_strings]
            else:
                known = [c for a in self._actions if isinstance(a, argparse._SubParsersAction) for c in a.choices]
            message += hint(m.group(1), known)
        sys.stderr.write(f"{self.prog}: error: {message} (--help lists the options)\n")
        sys.exit(2)


def _split_run(argv: List[str]):
    """``run NAME [-n N] ARGS...`` -> (NAME, N, ARGS): everything but ``-n N`` / ``--ranks N``
    goes to the case untouched (its own ``--help``, PETSc's single-dash options, negative
    numbers)."""
    name, rest, ranks, i = argv[1], [], "1", 2
    while i < len(argv):
        a = argv[i]
        if a in ("-n", "--ranks") and i + 1 < len(argv):
            ranks, i = argv[i + 1], i + 2
            continue
        if a.startswith("--ranks="):
            ranks = a.split("=", 1)[1]
        else:
            rest.append(a)
        i += 1
    return name, ranks, rest


def main(argv: Optional[List[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    root = checkout_root()
    parser = _parser(root)
    if len(argv) >= 2 and argv[0] == "run" and not argv[1].startswith("-"):
        name, ranks, rest = _split_run(argv)
        args = parser.parse_args(["run", name, "-n", ranks])
    else:
        args, rest = parser.parse_args(argv), []
    if args.command is None:
        parser.print_help()
        return 2
    if args.command == "cases":
        print(_cases_text(root))
        return 0
    if args.command == "plot":
        from .plot import plot_run
        try:
            written = plot_run(args.dir, times=args.times, vectors=args.vectors, pressure=args.pressure,
                               animation=args.animate, sensors=not args.no_sensors,
                               into=None if args.overwrite else os.path.join(args.dir, "plots"))
        except (FileNotFoundError, ValueError, RuntimeError) as err:
            print(f"cipedem plot: {err}", file=sys.stderr)
            return 1
        for path in written:
            print(path)
        return 0
    # run
    if root is None:
        print("cipedem run: no source checkout found (cases/ and run/env.sh)", file=sys.stderr)
        return 2
    name = args.name[:-3] if args.name.endswith(".py") else args.name
    if os.sep in name or "/" in name or name.startswith("."):
        # a case name only: a path would run any script, outside cases/ too
        print(f"cipedem run: {args.name!r} is a path; give a case name (cases/NAME.py)\n{_cases_text(root)}",
              file=sys.stderr)
        return 2
    script = os.path.join(root, "cases", f"{name}.py")
    if not os.path.isfile(script):
        from .suggest import hint
        print(f"cipedem run: no case {name!r}{hint(name, [n for n, _ in cases(root)])} (cipedem cases lists them)",
              file=sys.stderr)
        return 2
    if args.ranks < 1:
        parser.error(f"-n {args.ranks}: need at least one rank")
    env = case_environment(root)
    # -q: no mpiexec banner after a rank's non-zero exit (the case has printed its one-line
    # reason); a job ended by a signal, which -q would leave unexplained, is named here
    cmd = ["mpiexec", "-q", "-n", str(args.ranks), sys.executable, script, *absolute_paths(rest)]
    status = _supervise(cmd, cwd=root, env=env)
    if status > 128:
        import signal
        try:
            what = signal.Signals(status - 128).name
        except ValueError:
            what = f"signal {status - 128}"
        print(f"cipedem run: {name} ended by {what} (exit status {status})", file=sys.stderr)
    return status


#: the case options that name files or folders: relative to where `cipedem run` was called
PATH_OPTIONS = ("--output", "--restart")


def absolute_paths(argv: List[str], cwd: Optional[str] = None) -> List[str]:
    """``argv`` with the values of :data:`PATH_OPTIONS` made absolute against ``cwd`` (the
    caller's working directory): the case runs in the checkout, where a relative
    ``--output`` would otherwise land."""
    cwd = cwd or os.getcwd()
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in PATH_OPTIONS and i + 1 < len(argv) and argv[i + 1]:
            out += [a, os.path.join(cwd, argv[i + 1])]
            i += 2
            continue
        key, eq, value = a.partition("=")
        out.append(f"{key}={os.path.join(cwd, value)}" if eq and key in PATH_OPTIONS and value else a)
        i += 1
    return out


def _supervise(cmd: List[str], cwd: str, env: Dict[str, str]) -> int:
    """Run ``cmd`` (mpiexec) and pass SIGTERM, SIGINT and SIGHUP on to it, so that the job
    ends with this command (before, ``kill`` of `cipedem run` left mpiexec and its ranks
    running, orphaned); the ranks then write their last record and a
    checkpoint.  Returns the job's status, or 128 + the signal's number after a signal, as
    a shell reports it (Open MPI itself exits 1 then)."""
    import signal
    # its own session: a Ctrl-C at the terminal reaches this command only, which passes it on
    # once (Open MPI takes a second SIGINT as "abort now", before the ranks have written)
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, start_new_session=True)
    got = []

    def forward(signum, frame):
        got.append(signum)
        try:
            proc.send_signal(signum)
        except ProcessLookupError:
            pass

    old = {sig: signal.signal(sig, forward) for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)}
    try:
        status = proc.wait()
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    return 128 + got[0] if got else status


if __name__ == "__main__":
    sys.exit(main())
