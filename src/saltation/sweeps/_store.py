"""Results of a sweep: a Zarr store written point by point, and one xarray Dataset.

Layout of the Zarr group (one chunk per point, so one point is one write):

* ``values``  float64 (*grid dims, variable): every diagnostic of every task, and
  the wall time of the point as the last variable;
* ``error``   uint8 (*grid dims, byte): the point's error message, UTF-8, NUL padded;
* ``digest``  uint8 (*grid dims, 32): the SHA-256 of the point's ``values`` and ``error`` rows;
* ``status``  int8 (*grid dims): 0 pending, 1 done, 2 failed.

``status`` is written last and every chunk write is atomic (write to a temporary
file, then rename), so a point is either wholly in the store or pending: a sweep
killed at any moment loses no finished point, and a re-run computes exactly the
pending ones.

A store heals when it is opened: a point with a chunk file that cannot be read
(truncated, overwritten, garbled: every chunk carries a checksum), or whose
values and error no longer match the point's ``digest`` (a chunk file removed,
or one of another point put in its place), is reset to pending, so that the run
computes it again, and :attr:`SweepStore.notes` says so in one line; a store
whose metadata cannot be read is started afresh.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ._executors import ERROR_LENGTH
from ._grid import SweepGrid

__all__ = ["PENDING", "DONE", "FAILED", "SweepStore", "write_netcdf"]

PENDING, DONE, FAILED = 0, 1, 2
#: Name of the per-point wall-time variable (the only run-dependent variable).
ELAPSED = "elapsed"
#: Bytes of a point's checksum (SHA-256).
DIGEST_LENGTH = 32


def point_digest(values: np.ndarray, error: np.ndarray) -> np.ndarray:
    """The SHA-256 of one point's ``values`` (float64) and ``error`` (uint8) rows, as 32 uint8."""
    h = hashlib.sha256(np.ascontiguousarray(values, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(error, dtype=np.uint8).tobytes())
    return np.frombuffer(h.digest(), dtype=np.uint8)


def package_version() -> str:
    from .. import __version__

    return __version__


def _attr(value: Any) -> Any:
    # NetCDF attributes: strings and numbers only.
    if value is None:
        return "default"
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int | float | str):
        return value
    return json.dumps(value, default=repr)


class SweepStore:
    """The Zarr store of one grid's results.

    Parameters
    ----------
    path : str or Path
        Directory of the Zarr group (created if missing).
    grid : SweepGrid
        The grid. An existing store must hold the same grid (same
        :attr:`SweepGrid.grid_id`), unless ``overwrite`` is set.
    overwrite : bool
        Delete an existing store first.
    """

    def __init__(self, path: str | Path, grid: SweepGrid, *, overwrite: bool = False) -> None:
        import zarr

        self.path = Path(path)
        self.grid = grid
        self.variables = (*grid.variables, ELAPSED)
        # zarr arrays (typed loosely: zarr's stubs type group members as Array | Group)
        self._values: Any
        self._error: Any
        self._digest: Any
        self._status: Any
        #: One line per repair made on opening (damaged chunks, unreadable metadata).
        self.notes: list[str] = []
        #: Points whose stored result could not be read; they are pending again.
        self.repaired: list[tuple[int, ...]] = []
        if self.path.exists() and not overwrite:
            try:
                held = zarr.open_group(str(self.path), mode="r").attrs.get("grid_id")
            except FileNotFoundError:
                held = None
            except Exception as exc:  # damaged metadata (JSON, its keys): nothing can be decoded
                held = None
                self.notes.append(
                    f"sweep store {str(self.path)!r} could not be read ({type(exc).__name__}); starting it afresh"
                )
            # No grid id: the creation of the store itself was interrupted; nothing was computed.
            overwrite = held is None
        if overwrite and self.path.exists():
            shutil.rmtree(self.path)
        if self.path.exists():
            self._group = zarr.open_group(str(self.path), mode="r+")
            held = self._group.attrs.get("grid_id")
            if held != grid.grid_id:
                raise ValueError(
                    f"store {str(self.path)!r} holds results of another grid (id {held}, this grid {grid.grid_id}): "
                    "choose another output directory, or overwrite"
                )
            try:
                self._values = self._group["values"]
                self._error = self._group["error"]
                self._status = self._group["status"]
                self._digest = self._group["digest"] if "digest" in self._group else None
            except Exception as exc:  # an array's metadata is damaged: its chunks cannot be decoded
                self.notes.append(
                    f"sweep store {str(self.path)!r} could not be read ({type(exc).__name__}); starting it afresh"
                )
                shutil.rmtree(self.path)
            else:
                self._heal()
                return
        # The creation writes a handful of metadata files one at a time: a write that fails (a full disk,
        # a file-size limit) is then the only one in flight, and its error is the one reported (with
        # zarr's default concurrency a second write of the same store could fail beside it, printed as
        # an exception of a future nobody retrieved).
        with self._naming_failures(), zarr.config.set({"async.concurrency": 1}):
            self._create()

    def _create(self) -> None:
        import zarr
        from zarr.codecs import ZstdCodec

        grid = self.grid
        self.path.parent.mkdir(parents=True, exist_ok=True)
        group = zarr.open_group(str(self.path), mode="w")
        dims = grid.dims
        ones = (1,) * len(dims)
        # A checksum in every chunk: a garbled chunk is an error on reading (then healed), not wrong numbers.
        compressors = ZstdCodec(level=0, checksum=True)
        self._values = group.create_array(
            "values",
            shape=(*grid.shape, len(self.variables)),
            chunks=(*ones, len(self.variables)),
            dtype="f8",
            fill_value=np.nan,
            compressors=compressors,
            dimension_names=(*dims, "variable"),
        )
        self._error = group.create_array(
            "error",
            shape=(*grid.shape, ERROR_LENGTH),
            chunks=(*ones, ERROR_LENGTH),
            dtype="u1",
            fill_value=0,
            compressors=compressors,
            dimension_names=(*dims, "byte"),
        )
        self._digest = self._create_digest(group)
        self._status = group.create_array(
            "status", shape=grid.shape, chunks=ones, dtype="i1", fill_value=PENDING, compressors=compressors,
            dimension_names=dims,
        )  # fmt: skip
        # Attributes last: a store without grid_id is an incomplete creation.
        group.attrs.update(
            {
                "grid": grid.spec(),
                "variables": list(self.variables),
                "wavenumbers": grid.wavenumbers.tolist(),
                "saltation_version": package_version(),
                "grid_id": grid.grid_id,
            }
        )
        self._group = group

    @contextmanager
    def _naming_failures(self) -> Iterator[None]:
        # zarr's OSError names a chunk's temporary file, or nothing: name the store.
        try:
            yield
        except OSError as exc:
            if exc.errno is None:
                raise
            raise OSError(exc.errno, os.strerror(exc.errno), str(self.path)) from exc

    def _create_digest(self, group: Any) -> Any:
        from zarr.codecs import ZstdCodec

        ones = (1,) * len(self.grid.dims)
        return group.create_array(
            "digest", shape=(*self.grid.shape, DIGEST_LENGTH), chunks=(*ones, DIGEST_LENGTH), dtype="u1",
            fill_value=0, compressors=ZstdCodec(level=0, checksum=True), dimension_names=(*self.grid.dims, "sha256"),
        )  # fmt: skip

    def _reset(self, index: tuple[int, ...]) -> None:
        # Whole chunks are written without reading the old ones; status first, so that the
        # point is pending from here on whatever its other chunks hold.
        with self._naming_failures():
            self._status[index] = PENDING
            self._values[index] = np.full(len(self.variables), np.nan)
            self._error[index] = np.zeros(ERROR_LENGTH, dtype=np.uint8)
            self._digest[index] = np.zeros(DIGEST_LENGTH, dtype=np.uint8)

    def _note(self, lost: list[tuple[int, ...]], why: str, cause: str) -> None:
        if lost:
            where = ", ".join(self._describe(i) for i in lost[:3]) + (", ..." if len(lost) > 3 else "")
            self.notes.append(
                f"sweep store {str(self.path)!r}: {len(lost)} stored point{'s' if len(lost) > 1 else ''} {why} "
                f"({cause}: {where}); computing {'them' if len(lost) > 1 else 'it'} again"
            )

    def _heal(self) -> None:
        """Reset to pending every point with a chunk that cannot be read, or that fails its checksum;
        note those that held a result."""
        adopt = self._digest is None
        if adopt:  # a store of an earlier version: its chunks' own checksums vouch for it, once
            with self._naming_failures():
                self._digest = self._create_digest(self._group)
        arrays = (self._status, self._values, self._error, *(() if adopt else (self._digest,)))
        try:
            for array in arrays:
                array[...]
        except Exception:  # a damaged chunk (zstd, checksum, size): find it point by point
            lost = []
            for index in np.ndindex(*self.grid.shape):
                held: int | None = PENDING
                readable = True
                try:
                    held = int(self._status[index])
                except Exception:
                    held, readable = None, False
                for array in arrays[1:]:
                    try:
                        array[index]
                    except Exception:
                        readable = False
                if readable:
                    continue
                self._reset(index)
                if held != PENDING:
                    lost.append(tuple(int(i) for i in index))
            self.repaired = lost
            self._note(lost, "could not be read", "a damaged chunk file")
        self._verify(adopt)

    def _verify(self, adopt: bool) -> None:
        """Check every stored point against its digest (or, adopting an earlier store, record it)."""
        status = np.asarray(self._status[...])
        values = np.asarray(self._values[...])
        error = np.asarray(self._error[...])
        held = np.asarray(self._digest[...])
        lost = []
        for index in map(tuple, np.argwhere(status != PENDING)):
            index = tuple(int(i) for i in index)
            expected = point_digest(values[index], error[index])
            if adopt:
                with self._naming_failures():
                    self._digest[index] = expected
            elif not np.array_equal(expected, held[index]):
                self._reset(index)
                lost.append(index)
        self.repaired = [*self.repaired, *lost]
        self._note(lost, "failed the checksum", "a chunk file changed or went missing")

    def _describe(self, index: tuple[int, ...]) -> str:
        point = self.grid.point(index)
        return f"{point['model']} J={point['J']:g} k={point['k']:.6g}"

    # -------------------------------------------------------------- progress
    def status(self) -> np.ndarray:
        """Status of every point: :data:`PENDING`, :data:`DONE` or :data:`FAILED`."""
        return np.asarray(self._status[...])

    def pending(self, *, retry_failed: bool = False) -> list[tuple[int, ...]]:
        """Indices of the points still to compute, in C order."""
        st = self.status()
        todo = st == PENDING
        if retry_failed:
            todo |= st == FAILED
        return [tuple(int(i) for i in idx) for idx in np.argwhere(todo)]

    def write(self, result: dict[str, Any]) -> int:
        """Store one point's result (from :func:`evaluate_point`); return its status."""
        index = tuple(result["index"])
        row = np.array(
            [result["values"].get(v, math.nan) for v in self.variables[:-1]] + [result["elapsed"]], dtype=float
        )
        error = result["error"].encode("utf-8")[:ERROR_LENGTH]
        status = FAILED if result["error"] else DONE
        buf = np.zeros(ERROR_LENGTH, dtype=np.uint8)
        buf[: len(error)] = np.frombuffer(error, dtype=np.uint8)
        with self._naming_failures():
            self._values[index] = row
            self._error[index] = buf
            self._digest[index] = point_digest(row, buf)
            self._status[index] = status
        return status

    # --------------------------------------------------------------- dataset
    def to_dataset(self) -> xr.Dataset:
        """All points as one CF-style Dataset, dims ``(model, J, k or band_fraction, *swept options)``.

        A grid of wave numbers has the dimension ``k`` (the wave number itself); a
        grid of band fractions has ``band_fraction`` (the position across each
        band), since every (model, J) has a band of its own, with the wave numbers
        as the 2-D coordinate ``wavenumber``. Every diagnostic is a variable
        (``<task>_<key>``, NaN where not computed; yes/no values as int8 flags,
        -1 where not computed), with ``status`` (0 pending, 1 done, 2 failed),
        ``error`` (message, empty if none) and ``elapsed`` (wall seconds; the only
        run-dependent variable). Every variable has ``long_name`` and ``units``
        (see :mod:`saltation._metadata`).
        """
        from .._metadata import annotate
        from .._output import provenance_attributes

        grid = self.grid
        k_dim = "k" if grid.k_mode == "wavenumber" else "band_fraction"
        dims = ("model", "J", k_dim, *grid.dims[3:])
        values = np.asarray(self._values[...])
        raw = np.asarray(self._error[...])
        errors = np.array(
            [bytes(r).rstrip(b"\0").decode("utf-8", "replace") for r in raw.reshape(-1, raw.shape[-1])],
            dtype=object,
        ).reshape(grid.shape)
        data: dict[str, Any] = {name: (dims, values[..., i]) for i, name in enumerate(self.variables)}
        data["status"] = (
            dims,
            self.status(),
            {
                "long_name": "state of the point",
                "units": "1",
                "flag_values": np.array([PENDING, DONE, FAILED], dtype=np.int8),
                "flag_meanings": "pending done failed",
            },
        )
        data["error"] = (dims, errors.astype(str), {"long_name": "error message of the point (empty if none)"})
        coords: dict[str, Any] = {
            "model": ("model", np.array(grid.models, dtype=str), {"long_name": "saltation relation"}),
            "J": ("J", np.array(grid.J, dtype=float)),
            k_dim: (k_dim, np.array(grid.k_coordinate, dtype=float)),
            "wavenumber": (("model", "J", k_dim), np.array(grid.wavenumbers)),
        }
        for name, vals in grid.swept_options.items():
            coords[name] = (name, np.array(vals), {"long_name": f"swept option {name}", "units": "1"})
        ds = annotate(xr.Dataset(data, coords=coords))
        attrs = provenance_attributes(
            "saltation.sweeps.run_sweep", {f"option_{n}": _attr(v) for n, v in grid.fixed_options.items()},
            kind="sweep",
        )  # fmt: skip
        attrs.update(
            {
                "title": "saltation sweep",
                "tasks": ",".join(t.name for t in grid.task_objects),
                "k_mode": grid.k_mode,
                "grid": json.dumps(grid.spec(), sort_keys=True),
                "grid_id": grid.grid_id,
            }
        )
        ds.attrs.update(attrs)
        return ds


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` as NetCDF-4 (engine h5netcdf), atomically (:func:`saltation._output.write_dataset`)."""
    from .._output import write_dataset

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=FutureWarning)
        return write_dataset(ds, path)
