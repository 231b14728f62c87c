"""Command line interface: thin commands that parse, call the package, set the exit status.

Every user error ends in one line on stderr and exit status 2 (no traceback): Click's usage
errors, :class:`~ehfls_tune.app.cli_support.UserError` and the root of the package's errors,
:class:`~ehfls_tune.errors.EhflsError`, caught here once.  The commands
live by group in ``app/commands_simulate.py`` (simulate, gains, calibrate),
``app/commands_study.py`` (run, worker, show, report, paper-comparison) and
``app/commands_rig.py`` (export, check, codegen); this module is the ``ehfls-tune`` entry point.
"""

from __future__ import annotations

import signal
import sys

import click

from .app import commands_rig, commands_simulate, commands_study
from .app.cli_support import UserError
from .errors import EhflsError

__all__ = ["main"]


def _sigterm(signum, frame):
    raise KeyboardInterrupt  # unwinds like Ctrl-C: atomic writes remove their temp files


def _terminate_like_ctrl_c():
    """SIGTERM handled as SIGINT for the command's duration (main thread only): a partial
    output's temp file is removed, ``run`` finishes its batch; returns the old handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    try:
        return signal.signal(signal.SIGTERM, _sigterm)
    except (ValueError, OSError):
        return None


class _OneLineErrors(click.Group):
    """Click's usage errors (unknown flag, missing argument, bad type) as one line, exit 2."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        old_term = _terminate_like_ctrl_c()
        try:
            return super().main(*args, **kwargs)
        except click.UsageError as exc:
            where = f" ({exc.ctx.command_path})" if exc.ctx is not None else ""
            click.echo(f"ehfls-tune: error{where}: {exc.format_message()}", err=True)
            sys.exit(2)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except click.Abort:  # Click turns every KeyboardInterrupt (errors.Interrupted too) into Abort
            click.echo("ehfls-tune: interrupted", err=True)
            sys.exit(130)
        except EhflsError as exc:  # every error of the package (ehfls_tune.errors): one line, exit 2
            UserError(str(exc)).show()
            sys.exit(UserError.exit_code)
        finally:
            if old_term is not None:
                signal.signal(signal.SIGTERM, old_term)

    def format_commands(self, ctx, formatter):
        """The command list with each command's full first sentence (wrapped, never cut off)."""
        rows = [
            (name, cmd.get_short_help_str(limit=10_000))
            for name in self.list_commands(ctx)
            if (cmd := self.get_command(ctx, name)) is not None and not cmd.hidden
        ]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(
    cls=_OneLineErrors,
    context_settings={"help_option_names": ["-h", "--help"], "show_default": True, "max_content_width": 100},
)
@click.version_option(package_name="ehfls_tune")
def main() -> None:
    """Gain tuning and optimisation for electro-hydraulic force loading systems."""


for _command in commands_simulate.COMMANDS + commands_study.COMMANDS + commands_rig.COMMANDS:
    main.add_command(_command)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
