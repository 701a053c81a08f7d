"""Tests of the frames of runs drawn for live plots and movies (issue 21: reused artists,
and movies that draw only what changes)."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from pollenpde import ActinParameters, VesicleParameters, build_vesicle_model
from pollenpde.physics.actin.model import build_initial_state
from pollenpde.presentation.views import MovieScales, NetworkView, TubeView, movie_frames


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


def _actin_states(rng):
    params = ActinParameters(num_x=12, num_theta=16)
    early, late = build_initial_state(params), build_initial_state(params)
    late[0].data[...] = rng.uniform(0, 3, late[0].data.shape)
    return early, late


def test_an_updated_actin_frame_shows_what_a_fresh_one_does(rng):
    early, late = _actin_states(rng)
    first = NetworkView(early, 0.0, [0.0], [early[0].integral])
    second = NetworkView(late, 4.0, [0.0, 2.0, 4.0], [1.0, 2.0, 3.0])
    _check_update(first, second)


def _drawn_whole(view, size):
    """The view drawn on a fresh figure, every artist, as RGBA."""
    fig = plt.figure(figsize=size, dpi=80, layout="constrained")
    view.plot(fig=fig, action="none")
    fig.canvas.draw()
    pixels = np.array(fig.canvas.buffer_rgba())
    plt.close(fig)
    return pixels


def _check_movie(views, size):
    """A movie's frames, drawn in part onto the first's background, are the frames
    drawn whole (to the odd pixel where a tick meets a spine), and they change."""
    frames = list(movie_frames(views, size))
    assert len(frames) == len(views)
    for view, frame in zip(views, frames):
        whole = _drawn_whole(view, size)
        assert frame.shape == whole.shape
        assert np.any(frame != whole, axis=-1).mean() < 1e-3
    assert np.any(frames[0] != frames[-1], axis=-1).mean() > 0.01


def test_actin_movie_frames_are_the_frames_drawn_whole(rng):
    early, late = _actin_states(rng)
    scales = MovieScales(density=(0.0, 3.0), orientations=(-12.0, 9.0), times=(0.0, 4.0),
                         totals=(0.0, 4.0))  # fmt: skip
    views = [NetworkView(early, 0.0, [0.0], [early[0].integral], scales),
             NetworkView(late, 4.0, [0.0, 2.0, 4.0], [1.0, 2.0, 3.0], scales)]  # fmt: skip
    _check_movie(views, (14, 4))
    reference = views[0].plot(fig=plt.figure(), action="none")
    views[1]._update_plot(reference)  # a movie's frame keeps the movie's scales
    image, orientation, total = reference
    assert image.get_clim() == (0.0, 3.0)
    assert orientation.axes.get_ylim() == (-12.0, 9.0)
    assert total.axes.get_xlim() == (0.0, 4.0) and total.axes.get_ylim() == (0.0, 4.0)
    plt.close("all")


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_an_updated_tube_frame_shows_what_a_fresh_one_does(geometry):
    model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.8))
    filled, steady = model.initial_state(), model.steady_state()
    _check_update(TubeView(model, filled, 0.0), TubeView(model, steady, 1.0))


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_tube_movie_frames_are_the_frames_drawn_whole(geometry):
    model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.8))
    filled, steady = model.initial_state(), model.steady_state()
    scales = MovieScales(density=(0.0, float(max(filled.data.max(), steady.data.max()))),
                         longest_arrow=3.0)  # fmt: skip
    _check_movie([TubeView(model, filled, 0.0, scales), TubeView(model, steady, 1.0, scales)],
                 (5, 8))  # fmt: skip


def test_a_movie_needs_a_frame_and_the_run_s_scales(rng):
    with pytest.raises(ValueError, match="at least one frame"):
        next(movie_frames([], (5, 8)))
    early, _ = _actin_states(rng)
    with pytest.raises(ValueError, match="scales of the whole run"):
        next(movie_frames([NetworkView(early, 0.0, [0.0], [1.0])], (14, 4)))
