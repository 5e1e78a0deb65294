"""InputError's one-line message: where, then what; a megabyte-long value is cut."""

from stx.core.errors import LONGEST_WORD, InputError


def test_the_message_names_the_file_line_and_frame():
    assert str(InputError("bad", "a.amc", line=3)) == "a.amc:3: bad"
    assert str(InputError("bad", "a.json", frame=7)) == "a.json: frame 7: bad"
    assert str(InputError("bad", line=2)) == "line 2: bad"
    assert str(InputError("bad")) == "bad"


def test_a_huge_value_quoted_in_a_message_is_cut_to_its_ends():
    """A fuzzed job had PL=3 followed by a megabyte of 1s: the error was a megabyte long."""
    value = "PL=3" + "1" * 1_000_000 + "7"
    error = InputError(f"{value} is not an integer in 0..8", "D.JBI", line=153)
    message = str(error)
    assert len(message) < 200
    assert message.startswith("D.JBI:153: PL=3111") and message.endswith("17 is not an integer "
                                                                          "in 0..8")
    assert "(1000005 characters)" in message
    # a long but ordinary word (a path) is left whole
    path = "/data/" + "x" * (LONGEST_WORD - 6)
    assert InputError(f"no job in {path}").reason == f"no job in {path}"
