import math

import pytest
from omegaconf import OmegaConf

from neatm.sim import EXPERIMENTS, SimConfig, TaskConfig, task_for
from neatm.sim.config import PARTS, PhysicsConfig, migrate_flat


def sim_of(**flat) -> SimConfig:
    """A SimConfig built in Python from fields named as in the flat shape (the migration places them)."""
    return SimConfig(**{part: PARTS[part](**values) for part, values in migrate_flat(flat).items()})


def test_report_values():
    sim = SimConfig()
    assert (sim.arena.arena_size, sim.arena.target_depth) == (20.0, 4.0)  # table 1
    assert sim.arena.resource_sides() == (0.4, 0.6, 0.8) and sim.arena.resource_masses() == (
        1.0,
        3.0,
        6.0,
    )  # table 2
    assert (sim.arena.robot_diameter, sim.arena.robot_mass, sim.arena.max_speed) == (0.3, 0.7, 0.5)  # table 3
    assert sim.arena.drive_force == pytest.approx(5.0)  # 2 wheels x 0.075 N m / 3 cm
    assert sim.arena.max_turn_rate == pytest.approx(5.0)
    assert (sim.physics.control_hz, sim.physics.physics_hz, sim.physics.substeps) == (10.0, 60.0, 6)
    assert (
        sim.sensors.ultrasonic_range == 4.0
        and sim.sensors.ultrasonic_blind == 0.2
        and sim.sensors.ir_range == 0.3
    )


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
        sim_of(**kwargs)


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
    cfg = OmegaConf.merge(OmegaConf.structured(SimConfig), {"sensors": {"ir_fov": 7.0}})
    with pytest.raises(ValueError, match="sensors.ir_fov"):
        OmegaConf.to_object(cfg)
    assert math.isclose(OmegaConf.structured(SimConfig).sensors.ultrasonic_fov, math.radians(55))


def test_sensor_switches_are_checked():
    """The sensor switches (facts sheet (c)) take their names as strings, and refuse others by field."""
    sim = sim_of(sensor_field="triangle", resource_sensing="original", ir_response="gamma")
    assert (sim.sensors.sensor_field, sim.sensors.resource_sensing, sim.sensors.ir_response) == (
        "triangle",
        "original",
        "gamma",
    )
    with pytest.raises(ValueError, match="sensor_field must be one of"):
        sim_of(sensor_field="sphere")
    with pytest.raises(ValueError, match="ultrasonic_response"):
        sim_of(ultrasonic_response="log")
    # The triangle and the original's rules need tan(fov / 2): a field of view below pi.
    with pytest.raises(ValueError, match="ultrasonic_fov"):
        sim_of(sensor_field="triangle", ultrasonic_fov=math.pi)
    with pytest.raises(ValueError, match="ir_fov"):
        sim_of(wall_sensing="original", ir_fov=math.pi)
    sim_of(ir_fov=math.pi)  # an exact cone may be a half-plane
    with pytest.raises(ValueError, match="bottom_offset"):
        sim_of(bottom_offset=0.2)  # beyond the rim
    with pytest.raises(ValueError, match="ultrasonic_blind"):
        sim_of(ultrasonic_response="span", ultrasonic_blind=4.0)  # span divides by range - blind


def test_sensor_switches_compose_from_yaml():
    node = OmegaConf.merge(
        OmegaConf.structured(SimConfig), {"sensors": {"sensor_field": "triangle", "ir_response": "gamma"}}
    )
    sim = OmegaConf.to_object(node)
    assert sim.sensors.sensor_field == "triangle" and sim.sensors.ir_response == "gamma"


def test_world_presets():
    from neatm.sim.config import Drive, Joint
    from neatm.sim.presets import world_config

    original, report = world_config("original"), world_config("report")
    assert (original.drive.model, original.pickup.joint, original.physics.substeps) == (
        Drive.force,
        Joint.weld,
        1,
    )
    assert (report.drive.model, report.pickup.slots(), report.pickup.sticky_side) == (
        Drive.kinematic,
        (1, 2, 3),
        True,
    )
    assert world_config("original", physics={"damping": 0.0}).physics.damping == 0.0
    assert world_config("neatm") == SimConfig()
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
        sim_of(**kwargs)


def test_every_part_is_checked_by_its_declared_ranges():
    for name, part in PARTS.items():
        ranged = [f for f in part.__dataclass_fields__.values() if "range" in f.metadata]
        assert ranged, name
        f = next(f for f in ranged if f.default is not None)
        with pytest.raises(ValueError, match=f"{name}.{f.name} must be"):
            part(**{f.name: "many"})


def test_the_flat_shape_migrates_and_part_shapes_stay():
    nested = migrate_flat({"drive": "force", "placement": "boxes", "physics_hz": 10.0, "ir_range": 0.2})
    assert nested == {
        "drive": {"model": "force"},
        "placement": {"rule": "boxes"},
        "physics": {"physics_hz": 10.0},
        "sensors": {"ir_range": 0.2},
    }
    assert migrate_flat(nested) is nested
    with pytest.raises(ValueError, match="unknown fields \\['warp'\\]"):
        migrate_flat({"warp": 9})


def test_issue_19_fields_migrate_into_their_parts():
    flat = {
        "weld_bounce": True, "pickup_skin": 0.005, "friction_before_solve": True, "kick_before_solve": True,
        "kick_keeps_positions": True, "bounce_before_friction": True, "friction_per_iteration": True,
    }  # fmt: skip
    nested = migrate_flat(flat)
    assert nested == {
        "pickup": {"weld_bounce": True, "pickup_skin": 0.005},
        "physics": {k: True for k in flat if k not in ("weld_bounce", "pickup_skin")},
    }
    sim = sim_of(**flat, drive="force")
    assert sim.physics.friction_per_iteration and sim.pickup.weld_bounce


@pytest.mark.parametrize(
    "switches, needs",
    [
        ({"kick_before_solve": True}, "friction_before_solve"),
        ({"friction_per_iteration": True}, "friction_before_solve"),
        ({"friction_before_solve": True, "bounce_before_friction": True}, "kick_before_solve"),
        ({"friction_before_solve": True, "kick_keeps_positions": True}, "kick_before_solve"),
        ({"friction_before_solve": True, "friction_between_contacts": True}, "friction_per_iteration"),
    ],
)
def test_solver_order_switches_need_the_ones_they_build_on(switches, needs):
    with pytest.raises(ValueError, match=f"needs physics.{needs}"):
        PhysicsConfig(**switches)


def test_friction_before_solve_needs_the_force_drive():
    with pytest.raises(ValueError, match="needs the force drive"):
        SimConfig(physics=PhysicsConfig(friction_before_solve=True))


def test_calibration_overrides_take_dotted_and_unambiguous_bare_names():
    from neatm.sim.calibration import parse_overrides

    got = parse_overrides(
        {"physics.kick_before_solve": "true", "friction_before_solve": "true", "weld_bounce": "0"}
    )
    assert got == {"physics": {"kick_before_solve": "true", "friction_before_solve": "true"},
                   "pickup": {"weld_bounce": "0"}}  # fmt: skip
    for bad in ("warp", "physics.warp", "warp.damping"):
        with pytest.raises(SystemExit):
            parse_overrides({bad: "1"})


def test_importing_the_config_loads_no_chipmunk():
    import subprocess
    import sys

    code = "import sys, neatm.sim.config; sys.exit('pymunk' in sys.modules or 'numba' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
