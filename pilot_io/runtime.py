"""Process plumbing shared by the modes: logging, clean stop on SIGINT/SIGTERM, SDL hints."""

from __future__ import annotations

import faulthandler
import logging
import os
import signal
import sys

log = logging.getLogger("pilot_io")

EXIT_OK = 0
EXIT_ERROR = 1
EXIT_USAGE = 2  # bad arguments, profile or maneuver file (argparse uses 2 too)
EXIT_NO_DEVICE = 3


class UsageError(ValueError):
    """Bad command-line values found after parsing (exit code 2, one clear line)."""


def setup_logging(verbose: int = 0, quiet: bool = False) -> None:
    level = logging.WARNING if quiet else logging.DEBUG if verbose else logging.INFO
    logging.basicConfig(
        level=level, format="pilot-io %(levelname)s: %(message)s", stream=sys.stderr, force=True
    )


# a node's clean shutdown (the link's last message, the Zenoh session closed) ends well within it
SHUTDOWN_GRACE_S = 15.0


class StopFlag:
    """Set by SIGINT/SIGTERM; loops poll it so the Zenoh session closes through its context.

    The first signal also arms a watchdog, as the bridges' StopFlag does (bridges/link.py): if the
    contexts opened inside this one have not closed ``grace_s`` later (a Zenoh close waiting on a
    callback, a device that does not let go), every thread's stack goes to stderr and the process
    exits with status 1. Leaving this context disarms it."""

    def __init__(self, grace_s: float = SHUTDOWN_GRACE_S) -> None:
        self.stopped = False
        self.signal_name = ""
        self.grace_s = grace_s

    def __enter__(self) -> StopFlag:
        self._previous = {
            sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)
        }
        return self

    def __exit__(self, *exc) -> None:
        if self.stopped:
            faulthandler.cancel_dump_traceback_later()
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _on_signal(self, signum, _frame) -> None:
        if not self.stopped:
            faulthandler.dump_traceback_later(self.grace_s, exit=True)
        self.stopped = True
        self.signal_name = signal.Signals(signum).name

    def __bool__(self) -> bool:
        return self.stopped


def display_missing() -> str:
    """Why no window can open here ('' when one can): on Linux a window needs an X11 or Wayland
    display. Setting SDL_VIDEODRIVER yourself (``dummy`` for tests, with posted events) counts
    as having chosen where the window goes."""
    if not sys.platform.startswith("linux") or os.environ.get("SDL_VIDEODRIVER"):
        return ""
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return ""
    return "no display (DISPLAY and WAYLAND_DISPLAY are unset)"


def set_sdl_hints(need_window: bool) -> None:
    """Environment hints read by SDL at init; call before importing pygame.

    Joystick input must keep flowing without window focus (a cockpit runs the node in the
    background); without a display, SDL's dummy video driver lets the event loop run headless.
    """
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # keep stdout clean for --json
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    # SIGINT/SIGTERM are ours (StopFlag); SDL's own handlers would swallow one that arrives
    # during start-up, before StopFlag is installed, and the node would not stop
    os.environ.setdefault("SDL_NO_SIGNAL_HANDLERS", "1")
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if not need_window or (sys.platform.startswith("linux") and headless):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
