"""The Ray backend survives dead actors (needs the `ray` extra); its fitness is checked with the other
backends' in test_evaluator.py."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.ray
ray = pytest.importorskip("ray")


@pytest.mark.slow  # replacement actors start slowly (10-40 s on a loaded 2-core machine)
def test_dead_actor_is_replaced_and_its_unit_rerun(local_ray, tmp_path):
    from neatm.evaluate.dispatch import Dispatcher
    from neatm.evaluate.ray_backend import RayGroup

    from ._evaluate_helpers import die_once

    dispatcher = Dispatcher(RayGroup(die_once), 2, 2)
    units = [(str(tmp_path / "marker"), i) for i in range(4)]
    assert dict(dispatcher.map_unordered(units)) == {i: i * i for i in range(4)}
    assert dispatcher.replaced == 1
    dispatcher.close()
