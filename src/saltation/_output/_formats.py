"""The file formats saltation writes: their suffixes, what each starts with, and the NetCDF engine."""

from __future__ import annotations

from typing import Literal

__all__ = ["NETCDF_ENGINE", "KIND_ATTRIBUTE", "FIGURE_SUFFIXES", "ANIMATION_SUFFIXES", "NAME_MAX"]

#: NetCDF engine; h5netcdf needs no netCDF C library.
NETCDF_ENGINE: Literal["h5netcdf"] = "h5netcdf"
#: Global attribute naming the kind of a NetCDF file (the command that wrote it).
KIND_ATTRIBUTE = "saltation_file_kind"
#: Figure formats (matplotlib backends that need nothing beyond matplotlib).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
#: Animation formats: GIF via pillow, MP4 via ffmpeg (imageio-ffmpeg ships one).
ANIMATION_SUFFIXES = (".gif", ".mp4")
#: Longest file name most file systems take (bytes).
NAME_MAX = 255
#: What a file of each suffix starts with, to recognise "a file of another kind".
SIGNATURES: dict[str, tuple[bytes, ...]] = {
    ".nc": (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02"),
    ".png": (b"\x89PNG",),
    ".pdf": (b"%PDF",),
    ".svg": (b"<?xml", b"<svg"),
    ".gif": (b"GIF8",),
    ".mp4": (b"\x00\x00\x00",),
    ".html": (b"<!DOCTYPE html", b"<html"),
}
