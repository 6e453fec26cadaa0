"""The exchange laws' input checks (cipedem.exchange): a bad law or coefficient is refused
before any work, naming what is wrong."""
import pytest

from cipedem.exchange import DirectForcing, Drag, FreeSlip, exchange_law


@pytest.mark.parametrize("c_d", [0.0, -1.0, float("inf"), float("nan")])
def test_drag_coefficient_refused(c_d):
    with pytest.raises(ValueError, match="drag_coefficient must be finite and > 0"):
        Drag(c_d)
    with pytest.raises(ValueError, match="drag_coefficient must be finite and > 0"):
        exchange_law("drag", c_d)


def test_exchange_names_and_objects():
    assert isinstance(exchange_law("direct"), DirectForcing)
    law = exchange_law("drag", 2.5)
    assert isinstance(law, Drag) and law.drag_coefficient == 2.5
    mine = Drag(7.0)
    assert exchange_law(mine) is mine
    assert isinstance(exchange_law("slip"), FreeSlip)
    with pytest.raises(ValueError, match="exchange must be one of \\('direct', 'drag', 'slip'\\)"):
        exchange_law("stokes")

    class Half(DirectForcing):   # a user's law: the protocol inherited
        pass
    assert isinstance(exchange_law(Half()), Half)

    class NotALaw:
        has_source = False

        def relax(self, *a):
            pass
    with pytest.raises(ValueError, match="lacks bind, deposit, add_source, project, increment, pressure_acceleration, describe"):
        exchange_law(NotALaw())
