"""`trimap_from_defocus`: the automatic trimap, by either method."""
from __future__ import annotations

from .helpers import _check_images, _check_radii
from .labels import _border_unknown
from .options import TrimapOptions
from .paper import _paper_trimap
from .robust import _robust_trimap


def trimap_from_defocus(pinhole, foreground_focused, background_focused, rf, rb, options=None, *,
                        pinholes=None):
    """Classify every pixel as definite background, definite foreground or unknown.

    Parameters
    ----------
    pinhole, foreground_focused, background_focused : array_like
        The three pixel-aligned sensor images ``I_P``, ``I_F``, ``I_B``:
        H x W x 3 (or H x W) linear radiance in [0, 1].
    rf : float
        Blur radius in pixels of the foreground plane in the
        background-focused image ``I_B``.
    rb : float
        Blur radius in pixels of the background plane in the
        foreground-focused image ``I_F``.
    options : TrimapOptions, optional
        Method and parameters; defaults to ``TrimapOptions()`` (the robust
        method).
    pinholes : (array_like, array_like), optional
        The pinhole image as the foreground- and the background-focused
        sensor see it (`calibrate.pinhole_as_registered`, where a
        registration resampled them); the robust method compares each
        sensor with its own, and allows for ``options.registration_px`` of
        misregistration at edges.  Default: the pinhole image, no allowance.

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap: 0 background, 128 unknown, 255 foreground.
        A strip of ``options.border`` pixels along the image border is
        unknown (by default ``max(rf, rb)`` for ``"paper"``, none for
        ``"robust"``).

    Raises
    ------
    ValueError
        For images of different or unusable shapes, negative radii or bad
        options.

    Notes
    -----
    The ``"paper"`` method ignores the pinhole image; it uses the binary disk
    of `disk_footprint` both as the normalised averaging kernel and as the
    structuring element.
    """
    opts = TrimapOptions() if options is None else options
    opts.check()
    _check_images(pinhole, foreground_focused, background_focused)
    rf, rb = _check_radii(rf, rb)
    if pinholes is not None:
        if len(pinholes) != 2:
            raise ValueError("pinholes must be the pinhole image as the foreground- and background-focused sensors see it")
        _check_images(pinholes[0], pinholes[1], pinhole)
    if opts.method == "paper":
        tri, r = _paper_trimap(foreground_focused, background_focused, rf, rb, opts)
        border = r if opts.border is None else opts.border
    else:
        tri, r = _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts, pinholes)
        border = 0.0 if opts.border is None else opts.border
    return _border_unknown(tri, border)
