"""Reading text files for the motion readers: one error type for every way a file is bad."""

from __future__ import annotations

from pathlib import Path

from stx.core.errors import InputError

_SEPARATORS = str.maketrans({",": " ", "(": " ", ")": " "})


def read_text(path) -> str:
    """The file's text; empty, binary or undecodable files raise InputError.

    Accepts ASCII/UTF-8, with or without a byte-order mark, with CRLF or LF
    line ends (lines are split on LF and trailing CR counts as white space)
    or CR alone (old Mac files: each CR becomes LF).
    """
    path = Path(path)
    data = path.read_bytes()
    return decode_text(data, path)


def decode_text(data: bytes, source) -> str:
    """``data`` decoded as UTF-8 text; see :func:`read_text`."""
    if not data.strip():
        raise InputError("the file is empty", source=source)
    nul = data.find(b"\x00")
    if nul >= 0:
        raise InputError("binary file (NUL byte), not a text recording", source=source,
                         line=data.count(b"\n", 0, nul) + 1)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a text file (byte 0x{data[exc.start]:02x} is not UTF-8)",
                         source=source, line=data.count(b"\n", 0, exc.start) + 1) from None
    return cr_lines_to_lf(text)


def cr_lines_to_lf(text: str) -> str:
    """``text`` with CR line ends made LF when it has no LF at all (else unchanged)."""
    return text.replace("\r", "\n") if "\n" not in text else text


def tokenized_lines(text: str) -> list:
    """(line number, tokens, text) of each non-blank line of ASF-style text.

    ``#`` starts a comment; commas and parentheses are white space (ASF spec).
    """
    out = []
    for number, raw in enumerate(text.split("\n"), 1):
        cut = raw.find("#")
        if cut >= 0:
            raw = raw[:cut]
        tokens = raw.translate(_SEPARATORS).split()
        if tokens:
            out.append((number, tokens, raw))
    return out
