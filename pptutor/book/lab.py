"""Start JupyterLab for the course: localhost, a token, root or not, no network.

``make lab`` (or ``python -m pptutor.book.lab``) is how a student opens the
course. It

1. installs the course's JupyterLab settings into the environment
   (:func:`install_settings`): ``lab_settings/overrides.json`` goes to
   ``<prefix>/share/jupyter/lab/settings/overrides.d/pptutor.json`` (no news
   feed, no update check, extension manager off) and
   ``lab_settings/jupyter_lab_config.json`` into
   ``<prefix>/etc/jupyter/jupyter_lab_config.json`` (read-only extension
   manager that never asks PyPI, no news URL, no update checker),
   so even a plain ``.venv/bin/jupyter lab`` asks nothing of the internet;
2. marks the course's own notebooks as trusted (:func:`trust_notebooks`), so
   their stored outputs, the static meshcat views included, render as soon
   as a chapter is opened rather than only after it has been run;
3. runs ``jupyter lab`` on 127.0.0.1 with token authentication, the
   repository as its root (chapters, exercises and solutions side by side)
   and the chapters folder opened first, adding ``--allow-root`` only when
   the user is root (containers, CI images), where JupyterLab otherwise
   stops at once. JupyterLab prints the URL with its token.

:func:`lab_command` gives the command line without running it; the browser
test (``tests/test_lab.py``) starts Lab through it.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from pptutor.paths import ROOT

SETTINGS = Path(__file__).with_name("lab_settings")
OVERRIDES_NAME = "pptutor.json"
COURSE_FOLDERS = ("chapters", "exercises", "solutions")


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for key, value in extra.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def install_settings(prefix: Path | str = sys.prefix) -> list[Path]:
    """Install the course's Lab overrides and Lab server config under ``prefix``; return the two files.

    ``overrides.json`` becomes ``share/jupyter/lab/settings/overrides.d/pptutor.json``
    (a user's own ``overrides.json`` beside it still ranks above it);
    ``jupyter_lab_config.json`` is merged into ``etc/jupyter/jupyter_lab_config.json``
    (other keys already there are kept). Idempotent: a file already right is not rewritten.
    """
    prefix = Path(prefix)
    overrides = prefix / "share" / "jupyter" / "lab" / "settings" / "overrides.d" / OVERRIDES_NAME
    server = prefix / "etc" / "jupyter" / "jupyter_lab_config.json"
    written = []
    for src, dst, merge in ((SETTINGS / "overrides.json", overrides, False),
                            (SETTINGS / "jupyter_lab_config.json", server, True)):
        wanted = json.loads(src.read_text())
        if merge and dst.exists():
            wanted = _merge(json.loads(dst.read_text() or "{}"), wanted)
        text = json.dumps(wanted, indent=2) + "\n"
        if not dst.exists() or dst.read_text() != text:
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.write_text(text)
        written.append(dst)
    return written


def trust_notebooks(root: Path | str = ROOT, folders: tuple[str, ...] = COURSE_FOLDERS,
                    data_dir: Path | str | None = None) -> int:
    """Sign the course notebooks under ``root/<folders>`` as trusted (like ``jupyter trust``); return how many.

    Signatures go to the Jupyter data folder (``data_dir``, default the user's)
    that the server reads; a notebook edited later loses its trust until saved
    from Lab or signed again.
    """
    import nbformat  # noqa: PLC0415
    from nbformat.sign import NotebookNotary  # noqa: PLC0415

    if data_dir is not None:
        Path(data_dir).mkdir(parents=True, exist_ok=True)
    notary = NotebookNotary() if data_dir is None else NotebookNotary(data_dir=str(data_dir))
    n = 0
    for folder in folders:
        for path in sorted((Path(root) / folder).glob("*.ipynb")):
            nb = nbformat.read(path, as_version=4)
            if not notary.check_signature(nb):
                notary.sign(nb)
            n += 1
    return n


def is_root() -> bool:
    """True when this process runs as the superuser (JupyterLab then needs ``--allow-root``)."""
    return hasattr(os, "geteuid") and os.geteuid() == 0


def lab_command(root_dir: Path | str = ROOT, port: int | None = None, token: str | None = None,
                open_browser: bool = True, start_in: str = "chapters") -> list[str]:
    """The ``jupyter lab`` command line ``make lab`` runs (a list for :func:`subprocess.run`).

    ``port`` None lets Jupyter pick 8888 or the next free port; ``token`` None
    lets it make a random one. ``start_in`` is the folder (relative to
    ``root_dir``) the first page shows.
    """
    if port is not None and (isinstance(port, bool) or not isinstance(port, int) or not 0 < port < 65536):
        raise ValueError(f"port must be an int in 1..65535, got {port!r}")
    if token is not None and (not isinstance(token, str) or not token):
        raise ValueError("token must be a non-empty string (an empty token would turn authentication off)")
    cmd = [sys.executable, "-m", "jupyterlab",
           "--ServerApp.ip=127.0.0.1",
           f"--ServerApp.root_dir={Path(root_dir).resolve()}",
           f"--LabApp.default_url=/lab/tree/{start_in}",
           "--LabApp.extension_manager=readonly",
           "--LabApp.news_url=None",
           "--LabApp.check_for_updates_class=jupyterlab.handlers.announcements.NeverCheckForUpdate",
           "--ServerApp.open_browser=" + ("True" if open_browser else "False")]
    if port is not None:
        cmd += [f"--ServerApp.port={port}", "--ServerApp.port_retries=0"]
    if token is not None:
        cmd.append(f"--IdentityProvider.token={token}")
    if is_root():
        cmd.append("--allow-root")
    return cmd


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pptutor.book.lab", description=__doc__.splitlines()[0])
    parser.add_argument("--port", type=int, default=None, help="port (default: 8888 or the next free one)")
    parser.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    parser.add_argument("--no-trust", action="store_true", help="do not mark the course notebooks trusted")
    parser.add_argument("--install-settings", action="store_true",
                        help="only install the course's Lab settings into this environment, then exit")
    parser.add_argument("--print-command", action="store_true", help="print the jupyter lab command and exit")
    args = parser.parse_args(argv)
    try:
        for path in install_settings():
            print(f"Lab settings: {path}")
    except OSError as exc:                      # a shared, read-only environment: its owner installs them
        print(f"warning: could not install the course's Lab settings ({exc}); "
              f"run `python -m pptutor.book.lab --install-settings` as the environment's owner", file=sys.stderr)
        if args.install_settings:
            return 1
    if args.install_settings:
        return 0
    cmd = lab_command(port=args.port, open_browser=not args.no_browser)
    if args.print_command:
        print(" ".join(cmd))
        return 0
    if not args.no_trust:
        print(f"trusted {trust_notebooks()} course notebooks (their stored outputs render on opening)")
    print("starting JupyterLab on 127.0.0.1; open the URL with the token that it prints below. Ctrl-C stops it.",
          flush=True)
    os.execv(cmd[0], cmd)
    return 0  # pragma: no cover - execv does not return


if __name__ == "__main__":
    sys.exit(main())
