"""The entry points: ``main(argv)`` (one command, its exit status) and ``console()`` (the ``rotor-core``
script, with Ctrl-C honoured within a second).
"""

from __future__ import annotations

import os
import sys
import threading
import time

from ..errors import ModelError, excerpt
from .any_study import study_command
from .common import EXIT_BAD_INPUT, EXIT_INTERNAL, BadInput
from .machine import modes_command, statics_command
from .parser import build_parser
from .runs import reproduce_command, simulate_command, sweep_command
from .study_commands import (
    bifurcation_command,
    campbell_command,
    criticals_command,
    design_rings_command,
    frc_command,
    runup_command,
)

COMMANDS = {
    "bifurcation": bifurcation_command,
    "frc": frc_command,
    "statics": statics_command,
    "modes": modes_command,
    "simulate": simulate_command,
    "sweep": sweep_command,
    "runup": runup_command,
    "campbell": campbell_command,
    "criticals": criticals_command,
    "design-rings": design_rings_command,
    "reproduce": reproduce_command,
    "study": study_command,
}


def main(argv=None) -> int:
    from ..interrupts import interrupted
    from ..threads import single_blas_thread

    parser = build_parser()
    try:
        try:
            single_blas_thread()
        except ValueError as e:
            raise BadInput(str(e)) from None
        args = parser.parse_args(argv)
        return COMMANDS[args.command](args)
    except (BadInput, ModelError) as e:  # ModelError: in range one by one, not runnable together
        print(f"error: {excerpt(str(e))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `rotor-core ... | head`: the reader has gone; end quietly
        _quiet_stdout()
        return 141
    except Exception as e:  # an internal error: one line, not a traceback, unless asked for
        # Ctrl-C inside the compiled kernel comes back as a SystemError around it; inside other C code it can come
        # back as any exception without that context (seen once, under load): after Ctrl-C, every one is its end
        if interrupted(e) or _SIGINT.is_set():
            print("interrupted", file=sys.stderr)
            return 130
        if os.environ.get("ROTOR_CORE_DEBUG"):
            raise
        print(f"internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INTERNAL


def _quiet_stdout() -> None:
    """After a closed pipe: point stdout at /dev/null so the interpreter's final flush does not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


#: after Ctrl-C a command has this long to end by itself (keep what finished, say so) before it is ended
INTERRUPT_GRACE_S = 1.0


_SIGINT = threading.Event()  # set by the console's Ctrl-C handler (_honour_ctrl_c)


def _honour_ctrl_c() -> None:
    """Ctrl-C raises KeyboardInterrupt as usual, and the process ends with exit 130 at most INTERRUPT_GRACE_S later
    whatever it was doing: a KeyboardInterrupt raised inside compiled or C code can be swallowed there (seen once in
    a harmonic-balance curve that then kept running), and the outputs are written whole or not at all
    (rotor_core.atomic), so ending then leaves no half-written file."""
    import signal

    def end_later() -> None:
        time.sleep(INTERRUPT_GRACE_S)
        print("interrupted", file=sys.stderr)
        os._exit(130)

    def handler(signum, frame):
        if not _SIGINT.is_set():
            _SIGINT.set()
            threading.Thread(target=end_later, daemon=True).start()
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    default_hook = sys.unraisablehook

    def unraisable(u) -> None:
        # Ctrl-C inside a C callback (numba compiling: llvmlite's object-cache notifier) cannot propagate and
        # would print a traceback; the command still ends, by the KeyboardInterrupt that follows or the timer
        if not (isinstance(u.exc_value, KeyboardInterrupt) and _SIGINT.is_set()):
            default_hook(u)

    sys.unraisablehook = unraisable


def console() -> None:
    _honour_ctrl_c()
    sys.exit(main())
