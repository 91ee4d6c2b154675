import math

import pytest
from omegaconf import OmegaConf

from neatm.sim import EXPERIMENTS, SimConfig, TaskConfig, task_for


def test_report_values():
    sim = SimConfig()
    assert (sim.arena_size, sim.target_depth) == (20.0, 4.0)  # table 1
    assert sim.resource_sides() == (0.4, 0.6, 0.8) and sim.resource_masses() == (1.0, 3.0, 6.0)  # table 2
    assert (sim.robot_diameter, sim.robot_mass, sim.max_speed) == (0.3, 0.7, 0.5)  # table 3
    assert sim.drive_force == pytest.approx(5.0)  # 2 wheels x 0.075 N m / 3 cm
    assert sim.max_turn_rate == pytest.approx(5.0)
    assert (sim.control_hz, sim.physics_hz, sim.substeps) == (10.0, 60.0, 6)
    assert sim.ultrasonic_range == 4.0 and sim.ultrasonic_blind == 0.2 and sim.ir_range == 0.3


@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_task_for_matches_table_5(name):
    task = task_for(name)
    assert (task.n_small, task.n_medium, task.n_large) == EXPERIMENTS[name]
    assert task.n_robots == 20 and task.max_steps == 10_000 and task.name == name
    assert task.resource_sizes() == sorted(task.resource_sizes(), reverse=True)


def test_table_5_mixes():
    assert EXPERIMENTS == {"exp1": (15, 0, 0), "exp2": (5, 5, 5), "exp3": (0, 5, 10)}


def test_unknown_experiment_refused():
    with pytest.raises(ValueError, match="unknown experiment 'exp4'"):
        task_for("exp4")


def test_fitness_is_equation_5():
    task = task_for("exp2")
    assert task.fitness(30.0, 30.0, 2500) == pytest.approx(100 + 20 * 0.75)
    assert task.fitness(6.0, 30.0, 10_000) == pytest.approx(20.0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"physics_hz": 25.0}, "physics_hz"),
        ({"ir_fov": 4.0}, "ir_fov"),
        ({"ultrasonic_blind": 5.0}, "ultrasonic_blind"),
        ({"robot_mass": -1.0}, "robot_mass"),
        ({"solver_iterations": 0}, "solver_iterations"),
    ],
)
def test_sim_range_checks_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SimConfig(**kwargs)


def test_task_range_checks():
    with pytest.raises(ValueError, match="n_large"):
        TaskConfig(n_large=-1)
    with pytest.raises(ValueError, match="at least one resource"):
        TaskConfig(n_small=0, n_medium=0, n_large=0)


def test_configs_are_omegaconf_structured():
    for cls in (SimConfig, TaskConfig):
        cfg = OmegaConf.structured(cls)
        obj = OmegaConf.to_object(cfg)
        assert obj == cls()
    cfg = OmegaConf.merge(OmegaConf.structured(SimConfig), {"ir_fov": 7.0})
    with pytest.raises(ValueError, match="ir_fov"):
        OmegaConf.to_object(cfg)
    assert math.isclose(OmegaConf.structured(SimConfig).ultrasonic_fov, math.radians(55))


def test_sensor_switches_are_checked():
    """The sensor switches (facts sheet (c)) take their names as strings, and refuse others by field."""
    sim = SimConfig(sensor_field="triangle", resource_sensing="original", ir_response="gamma")
    assert (sim.sensor_field, sim.resource_sensing, sim.ir_response) == ("triangle", "original", "gamma")
    with pytest.raises(ValueError, match="sensor_field must be one of"):
        SimConfig(sensor_field="sphere")
    with pytest.raises(ValueError, match="ultrasonic_response"):
        SimConfig(ultrasonic_response="log")
    # The triangle and the original's rules need tan(fov / 2): a field of view below pi.
    with pytest.raises(ValueError, match="ultrasonic_fov"):
        SimConfig(sensor_field="triangle", ultrasonic_fov=math.pi)
    with pytest.raises(ValueError, match="ir_fov"):
        SimConfig(wall_sensing="original", ir_fov=math.pi)
    SimConfig(ir_fov=math.pi)  # an exact cone may be a half-plane
    with pytest.raises(ValueError, match="bottom_offset"):
        SimConfig(bottom_offset=0.2)  # beyond the rim
    with pytest.raises(ValueError, match="ultrasonic_blind"):
        SimConfig(ultrasonic_response="span", ultrasonic_blind=4.0)  # span divides by range - blind


def test_sensor_switches_compose_from_yaml():
    node = OmegaConf.merge(
        OmegaConf.structured(SimConfig), {"sensor_field": "triangle", "ir_response": "gamma"}
    )
    sim = OmegaConf.to_object(node)
    assert sim.sensor_field == "triangle" and sim.ir_response == "gamma"


def test_world_presets():
    from neatm.sim.config import Drive, Joint
    from neatm.sim.presets import world_config

    original, report = world_config("original"), world_config("report")
    assert (original.drive, original.joint, original.substeps) == (Drive.force, Joint.weld, 1)
    assert (report.drive, report.slots(), report.sticky_side) == (Drive.kinematic, (1, 2, 3), True)
    assert world_config("original", damping=0.0).damping == 0.0
    with pytest.raises(ValueError, match="unknown world 'mars'"):
        world_config("mars")


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"drive": "rocket"}, "drive"),
        ({"sticky_side": True}, "sticky_side"),
        ({"robot_restitution": 1.5}, "robot_restitution"),
        ({"spin_cut": 1.0}, "spin_cut"),
        ({"ramp_start": 0.6}, "ramp_start"),
        ({"small_slots": -1}, "small_slots"),
    ],
)
def test_world_switches_range_checked(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SimConfig(**kwargs)
