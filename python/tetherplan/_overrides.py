"""``--set KEY=VALUE``: overrides of scenario values on the command line (see Scene.load)."""

from __future__ import annotations

HELP = ("override a scenario value, e.g. --set rope_length=1.0 --set body.vertical_margin=0.05 "
        "--set 'distance=[0.3, 0.9]' (dotted keys, list elements as distance[1]; the value is "
        "YAML); validated as the file's values, dependent values are not adjusted (a shorter "
        "rope needs --set distance=... too); repeatable")


def parse_assignment(text: str) -> tuple:
    """``"KEY=VALUE"`` as ``(KEY, VALUE)``; ValueError naming the option otherwise."""
    key, equals, value = text.partition("=")
    if not equals or not key.strip():
        raise ValueError(f"--set expects KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def split_values(text: str) -> list:
    """The comma-separated YAML values of a sweep axis, commas inside [], {} or quotes kept:
    ``"0.8,[0.3, 0.7],'a,b'"`` -> ``["0.8", "[0.3, 0.7]", "'a,b'"]``."""
    values, depth, quote, start = [], 0, None, 0
    for index, char in enumerate(text):
        if quote:
            quote = None if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            values.append(text[start:index].strip())
            start = index + 1
    values.append(text[start:].strip())
    if depth != 0 or quote or any(value == "" for value in values):
        raise ValueError(f"--set: cannot split {text!r} into values (unbalanced brackets or "
                         "quotes, or an empty value)")
    return values


def add_set_option(parser, help_text: str = HELP) -> None:
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help=help_text)


def overrides_of(args) -> dict:
    """The ``--set`` options of parsed ``args`` as Scene.load's ``overrides`` (YAML text)."""
    return dict(parse_assignment(text) for text in args.overrides)
