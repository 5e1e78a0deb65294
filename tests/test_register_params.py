"""stx register --from-param / --to-param: the same messages as stx fk -p, naming the option."""

import pytest
from clihelpers import assert_one_line_error, run, run_json


@pytest.mark.parametrize("option, value, message", [
    ("--to-param", "nosuch=3", "Invalid value for --to-param: platform 'baxter' has no "
     "parameter 'nosuch'; its parameters: tool_length, frame"),
    ("--from-param", "nosuch=3", "Invalid value for --from-param: platform 'motoman' has no "
     "parameter 'nosuch'; its parameters: base_height, flange, tool_length"),
    ("--from-param", "tool_length=-1", "Invalid value for --from-param: platform 'motoman': "
     "need 0 <= tool_length < 1 m"),
    ("--to-param", "tool_length=abc", "Invalid value for --to-param: platform 'baxter': "
     "tool_length must be a number"),
    ("--to-param", "tool_length", "Invalid value for --to-param: 'tool_length' is not KEY=VALUE"),
    ("--from-param", "=1", "Invalid value for --from-param: '=1' is not KEY=VALUE"),
])
def test_bad_platform_parameters_name_the_option_and_platform(option, value, message, tmp_path):
    result = run("register", "--from", "motoman", "--to", "baxter", option, value,
                 "--store", tmp_path)
    assert_one_line_error(result, 2, message)
    assert not any(tmp_path.iterdir())  # refused before any registration was cached


def test_fk_still_names_param():
    result = run("fk", "motoman", "0", "0", "0", "0", "0", "-p", "tool_length=-1")
    assert_one_line_error(result, 2, "Invalid value for --param: platform 'motoman': need")


def test_comma_separated_numbers_are_a_list_and_other_commas_stay_text():
    from stx.cli.common import parse_params

    assert parse_params(["pulse_signs=1,1,1,1,1,-1", "pulses_per_degree=[1e3, 2e3]",
                         "tool_length=0.12", "asf=a,b.asf", "x=1,true"]) == {
        "pulse_signs": [1, 1, 1, 1, 1, -1], "pulses_per_degree": [1000.0, 2000.0],
        "tool_length": 0.12, "asf": "a,b.asf", "x": "1,true"}
    # the platform's own check then names what is wrong, not the value's form
    assert_one_line_error(run("fk", "motoman", "0,0,0,0,0,0", "-p", "pulse_signs=1,1,1,1,1,0"),
                          2, "pulse_signs must be 6 values of +1 or -1")
    flipped = run_json("fk", "motoman", "0,0,0,0,0,0", "-p", "pulse_signs=1,1,1,1,1,-1")
    assert flipped["position"] == run_json("fk", "motoman", "0,0,0,0,0,0")["position"]
