"""``tetherplan --version``: the bindings' and the loaded library's versions and where it is."""

from __future__ import annotations

import argparse


class _VersionAction(argparse.Action):
    """Prints one unwrapped line (argparse's own "version" action wraps long paths) and exits."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="print the versions of the bindings and the library and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        from . import __version__, lowlevel  # equal versions: checked at import

        print(f"tetherplan: bindings {__version__}, library {lowlevel.version()} "
              f"({lowlevel.LIBRARY_PATH})")
        parser.exit()


def add_version_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--version", action=_VersionAction)
