import json

import pytest

from neatm.morph.genes import SENSOR_CODEC, morphology_of, save_morphology, with_morphology
from neatm.sim import KHEPERA, MINIMAL, Morphology, MorphologyError, Sensor, SensorType, get_morphology

from .morph_helpers import genome_with


def test_input_nodes_carry_the_morphology_in_column_order():
    g = genome_with(KHEPERA)
    assert g.input_nodes[0].payload is None  # the bottom sensor
    assert [n.payload for n in g.input_nodes[1:]] == list(KHEPERA.sensors)
    assert morphology_of(g).sensors == KHEPERA.sensors
    assert morphology_of(g).n_inputs == g.n_inputs


def test_with_morphology_refuses_a_genome_with_the_wrong_number_of_inputs():
    g = genome_with(MINIMAL)
    with pytest.raises(ValueError, match="has 3 inputs but morphology 'khepera' needs 7"):
        with_morphology(g, KHEPERA)


def test_morphology_of_names_the_input_without_a_sensor():
    g = genome_with(MINIMAL)
    g.input_nodes[2].payload = None
    with pytest.raises(ValueError, match="input 2 .* carries no sensor gene"):
        morphology_of(g)
    g = genome_with(MINIMAL)
    g.input_nodes[0].payload = Sensor(SensorType.IR, 0.0)
    with pytest.raises(ValueError, match="input 0 is the bottom sensor"):
        morphology_of(g)


def test_sensor_codec_round_trip_and_clear_errors():
    s = Sensor(SensorType.ULTRASONIC, -2.5, 0.3)
    assert SENSOR_CODEC.decode(json.loads(json.dumps(SENSOR_CODEC.encode(s)))) == s
    with pytest.raises(MorphologyError, match="exactly the keys"):
        SENSOR_CODEC.decode({"type": "ir", "bearing": 0.0})
    with pytest.raises(MorphologyError, match="unknown sensor type"):
        SENSOR_CODEC.decode({"type": "camera", "bearing": 0.0, "orientation": 0.0})
    with pytest.raises(MorphologyError, match="orientation"):
        SENSOR_CODEC.decode({"type": "ir", "bearing": 0.0, "orientation": 2.0})
    with pytest.raises(TypeError):
        SENSOR_CODEC.encode(None)


def test_morphology_json_round_trip_loads_in_the_simulator(tmp_path):
    morph = Morphology((Sensor(SensorType.IR, 1.0, -0.4), Sensor(SensorType.ULTRASONIC, -3.0, 1.2)))
    g = genome_with(morph, genome_id=42)
    path = tmp_path / "morphology.json"
    saved = save_morphology(g, path)
    assert saved.name == "genome-42"
    loaded = get_morphology(str(path))  # what the simulator, replay and the fixed method call
    assert loaded == saved
    assert loaded.sensors == morph.sensors
    assert [p.name for p in tmp_path.iterdir()] == ["morphology.json"]  # no temp file left behind


@pytest.mark.parametrize(
    "text, message",
    [
        ("{not json", "not valid JSON"),
        ('{"format": "neatm.genome", "version": 1, "sensors": []}', "not a neatm morphology"),
        ('{"format": "neatm.morphology", "version": 9, "sensors": []}', "unsupported morphology version"),
        ('{"format": "neatm.morphology", "version": 1, "sensors": [{"type": "ir"}]}', "sensor 0 must have"),
        (
            '{"format": "neatm.morphology", "version": 1, '
            '"sensors": [{"type": "ir", "bearing": 7.0, "orientation": 0.0}]}',
            "sensor 0: sensor bearing 7.0 is outside",
        ),
    ],
)
def test_a_malformed_morphology_file_gets_a_clear_error(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(MorphologyError, match=message):
        get_morphology(str(path))
