"""The three input streams: image sequences, video files, arrays; a clip of all three."""
from __future__ import annotations

import os
import re

import cv2
import numpy as np

from .. import io

from .options import ENCODINGS


def _decode_8bit(bgr, encoding):
    """Linear float32 RGB from an 8-bit BGR video frame."""
    rgb = np.ascontiguousarray(bgr[..., ::-1])
    if encoding == "linear":
        return (rgb.astype(np.float32) / 255.0)
    return io.srgb8_to_linear(rgb)


def read_frame_file(path, encoding, bayer=None, name="pinhole"):
    """A frame file as (H, W, 3) linear float32: `io.read_rgb` (grey repeated), or with a Bayer
    pattern the file's single-channel mosaic demosaiced (`defocusmatte.bayer.read_mosaic`)."""
    if bayer is None:
        return io.read_rgb(path, encoding=encoding)
    from .. import bayer as bayer_module
    return bayer_module.read_mosaic(path, bayer, encoding=encoding, what=f"{name} stream frame")


class ImageSequence:
    """Frames of an image-sequence pattern such as ``pinhole_%04d.png``.

    Parameters
    ----------
    pattern : str or Path
        A path whose file name holds one printf integer field (``%d``,
        ``%04d``); ``%%`` is a literal percent sign.  The frames are the
        existing files that match, numbered by that field.
    name : str
        The stream's name in messages ("pinhole", ...).
    encoding : {"auto", "srgb", "linear"}
        How `defocusmatte.io.read_rgb` decodes the files.
    """

    kind = "sequence"

    def __init__(self, pattern, name="pinhole", encoding="auto", bayer=None):
        self.name = name
        self.pattern = str(pattern)
        self.encoding = encoding
        self.bayer = bayer  # the Bayer pattern of single-channel mosaic files, or None
        folder, base = os.path.split(self.pattern)
        if "%" in folder.replace("%%", ""):
            raise ValueError(f"{name} pattern {self.pattern}: the frame number must be in the file name")
        fields = re.findall(r"%(0?\d*)d", base.replace("%%", ""))
        if len(fields) != 1 or re.search(r"%(?!%|0?\d*d)", base.replace("%%", "")):
            raise ValueError(f"{name} pattern {self.pattern} must hold exactly one %d or %0Nd field")
        regex = ""
        for part in re.split(r"(%%|%0?\d*d)", base):
            if part == "%%":
                regex += "%"
            elif re.fullmatch(r"%0?\d*d", part):
                width = part[1:-1]
                regex += r"(\d{%d,})" % int(width) if width else r"(\d+)"
            else:
                regex += re.escape(part)
        folder = folder or "."
        if not os.path.isdir(folder):
            raise ValueError(f"{name} stream: folder not found: {folder}")
        found = {}
        for entry in os.listdir(folder):
            match = re.fullmatch(regex, entry)
            if match and os.path.isfile(os.path.join(folder, entry)):
                found.setdefault(int(match.group(1)), os.path.join(folder, entry))
        if not found:
            raise ValueError(f"{name} stream: no file matches {self.pattern}")
        self.numbers = sorted(found)
        self._paths = found
        first = read_frame_file(found[self.numbers[0]], encoding, bayer, name)
        self.size = (first.shape[1], first.shape[0])  # width, height
        self.fps = None

    def __len__(self):
        return len(self.numbers)

    def path(self, position):
        """The file of the frame at `position` (0-based)."""
        return self._paths[self.numbers[position]]

    def read(self, position):
        """The frame at `position` as (H, W, 3) linear float32."""
        path = self.path(position)
        image = read_frame_file(path, self.encoding, self.bayer, self.name)
        if (image.shape[1], image.shape[0]) != self.size:
            raise ValueError(f"{self.name} stream: {path} is {image.shape[1]}x{image.shape[0]}, "
                             f"the stream's first frame {self.size[0]}x{self.size[1]}")
        return image

    def close(self):
        """Nothing to release."""


class VideoFile:
    """Frames of a video file, read with ``cv2.VideoCapture``.

    8-bit frames are turned from BGR into RGB and decoded from sRGB to
    linear values (``encoding="linear"``: divided by 255 only).  Frames are
    numbered 0, 1, ... in file order; reading is sequential (reading an
    earlier frame reopens the file and decodes forward, so it is exact).
    """

    kind = "video"

    def __init__(self, path, name="pinhole", encoding="auto"):
        self.name = name
        self.file = str(path)
        self.encoding = encoding
        self._cap = None
        self._open()
        cap = self._cap
        width = int(round(cap.get(cv2.CAP_PROP_FRAME_WIDTH)))
        height = int(round(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
        count = int(round(cap.get(cv2.CAP_PROP_FRAME_COUNT)))
        if count <= 0:  # no count in the container: decode through once
            count = 0
            while cap.grab():
                count += 1
            self._open()
        fps = cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if fps and np.isfinite(fps) and fps > 0 else None
        self.size = (width, height)
        self.numbers = list(range(count))
        if count == 0 or width <= 0 or height <= 0:
            raise ValueError(f"{name} stream: {self.file} holds no readable video frames")

    def _open(self):
        if self._cap is not None:
            self._cap.release()
        self._cap = cv2.VideoCapture(io.opencv_path(self.file))
        if not self._cap.isOpened():
            raise ValueError(f"{self.name} stream: cannot open video {self.file}")
        self._next = 0

    def __len__(self):
        return len(self.numbers)

    def path(self, position):
        """None: frames of a video are not files."""
        return None

    def read(self, position):
        """The frame at `position` as (H, W, 3) linear float32."""
        if position < 0 or position >= len(self.numbers):
            raise ValueError(f"{self.name} stream: no frame {position} (the video has {len(self.numbers)})")
        if position < self._next:
            self._open()
        while self._next < position:
            if not self._cap.grab():
                raise ValueError(f"{self.name} stream: {self.file} ended at frame {self._next}")
            self._next += 1
        ok, frame = self._cap.read()
        if not ok or frame is None:
            raise ValueError(f"{self.name} stream: {self.file} ended at frame {position}")
        self._next += 1
        if frame.ndim == 2:
            frame = np.repeat(frame[..., None], 3, axis=2)
        if frame.dtype != np.uint8:
            raise ValueError(f"{self.name} stream: only 8-bit video frames are supported, got {frame.dtype}")
        return _decode_8bit(frame[..., :3], self.encoding)

    def close(self):
        """Release the capture."""
        if self._cap is not None:
            self._cap.release()
            self._cap = None


class ArrayStream:
    """Frames given as a list of (H, W, 3) linear float arrays, numbered 0, 1, ..."""

    kind = "arrays"

    def __init__(self, frames, name="pinhole"):
        self.name = name
        self._frames = [np.asarray(f) for f in frames]
        if not self._frames:
            raise ValueError(f"{name} stream holds no frames")
        for k, f in enumerate(self._frames):
            if f.ndim != 3 or f.shape[2] != 3 or not np.issubdtype(f.dtype, np.floating):
                raise ValueError(f"{name} stream: frame {k} must be an H x W x 3 float array, "
                                 f"got {f.dtype} {f.shape}")
        self.size = (self._frames[0].shape[1], self._frames[0].shape[0])
        for k, f in enumerate(self._frames):
            if (f.shape[1], f.shape[0]) != self.size:
                raise ValueError(f"{name} stream: frame {k} is {f.shape[1]}x{f.shape[0]}, "
                                 f"frame 0 {self.size[0]}x{self.size[1]}")
        self.numbers = list(range(len(self._frames)))
        self.fps = None

    def __len__(self):
        return len(self._frames)

    def path(self, position):
        """None: the frames are in memory."""
        return None

    def read(self, position):
        """The frame at `position` as float32."""
        return np.ascontiguousarray(self._frames[position], dtype=np.float32)

    def close(self):
        """Nothing to release."""


def open_stream(source, name="pinhole", encoding="auto", bayer=None):
    """A stream from a video file, an image-sequence pattern or a list of arrays.

    Parameters
    ----------
    source : str, Path or sequence of arrays
        A path holding ``%`` is an image-sequence pattern (`ImageSequence`);
        any other path is a video file (`VideoFile`); a list or tuple of
        arrays is an `ArrayStream`.
    name : str
        The stream's name in messages.
    encoding : {"auto", "srgb", "linear"}
    bayer : str, optional
        The files are single-channel mosaics with this Bayer pattern (image sequences only).

    Returns
    -------
    ImageSequence, VideoFile or ArrayStream
    """
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    if bayer is not None and (isinstance(source, (list, tuple)) or "%" not in os.path.basename(os.fspath(source))):
        raise ValueError(f"{name} stream: Bayer input needs an image sequence (demosaic arrays with "
                         f"defocusmatte.bayer.demosaic first)")
    if isinstance(source, (list, tuple)):
        return ArrayStream(source, name)
    if not isinstance(source, (str, os.PathLike)):
        raise ValueError(f"{name} stream must be a video file, an image-sequence pattern or a list of arrays")
    text = os.fspath(source)
    if "%" in os.path.basename(text):
        return ImageSequence(text, name, encoding, bayer)
    if not os.path.isfile(text):
        raise ValueError(f"{name} stream not found: {text}")
    return VideoFile(text, name, encoding)


def parse_frame_range(text):
    """``"A:B"`` -> (A, B): frames A <= n < B; either end may be left out
    (``"A:"``, ``":B"``); ``"N"`` is frame N alone.  None -> (None, None)."""
    if text is None:
        return None, None
    if isinstance(text, (tuple, list)) and len(text) == 2:
        start, stop = text
    else:
        match = re.fullmatch(r"\s*(-?\d*)\s*(:\s*(-?\d*))?\s*", str(text))
        if not match or (match.group(2) is None and not match.group(1)):
            raise ValueError(f"frame range must look like A:B (frames A to B-1), got {text!r}")
        start = int(match.group(1)) if match.group(1) else None
        if match.group(2) is None:
            stop = start + 1
        else:
            stop = int(match.group(3)) if match.group(3) else None
    for v in (start, stop):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0):
            raise ValueError(f"frame numbers must be integers >= 0, got {text!r}")
    if start is not None and stop is not None and stop <= start:
        raise ValueError(f"frame range {text!r} is empty (B must be larger than A)")
    return start, stop


class Clip:
    """Three streams that agree in size and length, and the frames chosen.

    ``positions`` are the chosen frames' 0-based positions in the streams,
    ``numbers`` their frame numbers (the pinhole stream's).
    """

    def __init__(self, streams, positions):
        self.streams = tuple(streams)
        self.positions = list(positions)
        self.all_numbers = list(self.streams[0].numbers)
        self.numbers = [self.all_numbers[p] for p in self.positions]
        self.size = self.streams[0].size
        self.length = len(self.streams[0])
        self.fps = next((s.fps for s in self.streams if s.fps), None)
        self._cache = {}

    def read(self, position):
        """(pinhole, foreground, background) at `position`, float32 linear (cached)."""
        if position not in self._cache:
            self._cache[position] = tuple(s.read(position) for s in self.streams)
        return self._cache[position]

    def refs(self, position, paths_allowed=True):
        """Per stream a file path (image sequences, when allowed) or the frame array."""
        out = []
        for k, s in enumerate(self.streams):
            path = s.path(position) if paths_allowed else None
            out.append(path if path is not None else self.read(position)[k])
        return tuple(out)

    def forget_before(self, position):
        """Drop cached frames before `position`."""
        for p in [p for p in self._cache if p < position]:
            del self._cache[p]

    def close(self):
        """Release the streams."""
        self._cache.clear()
        for s in self.streams:
            s.close()


def open_streams(pinhole, foreground, background, *, frames=None, encoding="auto", bayer=None):
    """Open the three streams, check that they agree, choose the frames.

    Parameters
    ----------
    pinhole, foreground, background : str, Path or list of arrays
        See `open_stream`.
    frames : str or (int, int), optional
        ``"A:B"``: frames numbered A <= n < B (see `parse_frame_range`);
        None: all.
    encoding : {"auto", "srgb", "linear"}
    bayer : dict, optional
        {stream name: Bayer pattern} of the streams that hold mosaics.

    Returns
    -------
    Clip

    Raises
    ------
    ValueError
        Naming the stream that differs in size or length, or a range that
        selects no frame.
    """
    start, stop = parse_frame_range(frames)
    streams = []
    try:
        for name, source in (("pinhole", pinhole), ("foreground", foreground), ("background", background)):
            streams.append(open_stream(source, name, encoding, (bayer or {}).get(name)))
        first = streams[0]
        for s in streams[1:]:
            if s.size != first.size:
                raise ValueError(f"the {s.name} stream is {s.size[0]}x{s.size[1]} but the pinhole stream "
                                 f"is {first.size[0]}x{first.size[1]}")
        for s in streams[1:]:
            if len(s) != len(first):
                raise ValueError(f"the {s.name} stream has {len(s)} frames but the pinhole stream has "
                                 f"{len(first)}")
        positions = [p for p, n in enumerate(first.numbers)
                     if (start is None or n >= start) and (stop is None or n < stop)]
        if not positions:
            raise ValueError(f"frame range {frames!r} selects no frame (the streams hold frames "
                             f"{first.numbers[0]}..{first.numbers[-1]})")
        return Clip(streams, positions)
    except BaseException:
        for s in streams:
            s.close()
        raise


