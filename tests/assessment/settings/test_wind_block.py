"""The scenario's ``wind:`` block: the wind model with its parameters in one place, read as the top-level spelling
(``wind_model`` and the blocks) that files of earlier versions use; each misuse is refused naming the key."""
import pytest

from assessment.settings.scenario import Scenario
from wind.records import InputError, load_record

HEAD = "schema_version: 1\nname: wind block\nsource: test\n"
GUST = "{characteristic_frequency_hz: 0.2, reported_speed: peak}"


def _scenario(tmp_path, body):
    path = tmp_path / "scenario.yaml"
    path.write_text(HEAD + body)
    return load_record(Scenario, path)


def test_the_wind_block_is_the_flat_spelling(tmp_path):
    block = _scenario(tmp_path, f"wind:\n  model: chinese_hat\n  gust: {GUST}\n  unsteady: {{realisations: 3}}\n"
                                "solver: {method: transient}\n")
    flat = _scenario(tmp_path, f"wind_model: chinese_hat\ngust: {GUST}\nunsteady: {{realisations: 3}}\n"
                               "solver: {method: transient}\n")
    assert block == flat
    assert block.wind_model == "chinese_hat" and block.gust.reported_speed == "peak"


def test_a_model_without_parameters(tmp_path):
    assert _scenario(tmp_path, "wind: {model: steady}\n").wind_model == "steady"


@pytest.mark.parametrize("body, key, words", [
    ("wind: {model: chinese_hat}\nwind_model: steady\n", "wind", "given twice"),
    (f"wind: {{model: stochastic}}\ngust: {GUST}\n", "wind", "given twice"),
    ("wind: {gust: {}}\n", "wind", "missing key wind.model"),
    ("wind: {model: hurricane}\n", "wind.model", "expected one of"),
    ("wind: {model: steady, gust: {}}\n", "wind", "takes no parameter blocks"),
    ("wind: {model: chinese_hat, turbulence: {}}\n", "wind", "takes ['gust', 'unsteady']"),
    ("wind: stochastic\n", "wind", "expected a mapping"),
    ("wind: {model: chinese_hat, gust: {reported_speed: top}}\nsolver: {method: transient}\n",
     "wind.gust", "unknown reported_speed"),
    ("wind: {model: chinese_hat}\n", "solver.method", "needs solver.method: transient"),
])
def test_a_misused_wind_block_names_the_key(tmp_path, body, key, words):
    with pytest.raises(InputError) as err:
        _scenario(tmp_path, body)
    assert err.value.key_path == key and words in str(err.value), str(err.value)
