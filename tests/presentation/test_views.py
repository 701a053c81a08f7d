"""Tests of the frames of runs drawn for live plots and movies (issue 21: reused artists)."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from pollenpde import ActinParameters, VesicleParameters, build_vesicle_model
from pollenpde.presentation.views import NetworkView, TubeView


def _artist_data(reference):
    """The arrays each artist of a view's plot shows."""
    data = []
    for artist in reference:
        if hasattr(artist, "U"):  # arrows
            data += [np.asarray(artist.U), np.asarray(artist.V)]
        elif hasattr(artist, "get_clim"):  # image
            data += [np.asarray(artist.get_array()), np.asarray(artist.get_clim())]
        else:  # line
            data += [np.asarray(artist.get_xdata()), np.asarray(artist.get_ydata())]
    return data


def _check_update(first, second):
    """`second` put into the artists of `first`'s plot shows what it shows drawn anew,
    and not what `first` showed."""
    reference = first.plot(fig=plt.figure(), action="none")
    before = _artist_data(reference)
    second._update_plot(reference)
    updated = _artist_data(reference)
    fresh = _artist_data(second.plot(fig=plt.figure(), action="none"))
    plt.close("all")
    for shown, drawn in zip(updated, fresh, strict=True):
        np.testing.assert_allclose(shown, drawn)
    assert not np.allclose(before[0], updated[0], equal_nan=True)


def test_an_updated_actin_frame_shows_what_a_fresh_one_does(rng):
    params = ActinParameters(num_x=12, num_theta=16)
    early, late = params.make_initial_state(), params.make_initial_state()
    late[0].data[...] = rng.uniform(0, 3, late[0].data.shape)
    first = NetworkView(early, 0.0, [0.0], [early[0].integral])
    second = NetworkView(late, 4.0, [0.0, 2.0, 4.0], [1.0, 2.0, 3.0])
    _check_update(first, second)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_an_updated_tube_frame_shows_what_a_fresh_one_does(geometry):
    model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.8))
    filled, steady = model.initial_state(), model.steady_state()
    _check_update(TubeView(model, filled, 0.0), TubeView(model, steady, 1.0))
