"""Every public name of tactile_opt.geometry exists (an __all__ naming nothing is a defect)."""

import tactile_opt.geometry as geometry


def test_every_public_name_exists():
    missing = [name for name in geometry.__all__ if not hasattr(geometry, name)]
    assert missing == []
    assert sorted(set(geometry.__all__)) == sorted(geometry.__all__)
