"""Output files that a user can trust: checked before any work, written atomically.

Every file saltation writes goes through this module:

* :func:`check_output_path` runs before any computation, so a bad path costs
  nothing: the folder must exist and be writable, the suffix must fit the file
  kind, the path must not be a directory or a device, and an existing file of
  another kind is refused unless ``overwrite``.
* :func:`write_dataset` and :func:`save_figure_atomic` write to a temporary file
  in the destination folder, flush it to disk and rename it over the target
  (``os.replace`` is atomic on POSIX), so a kill during the write leaves either
  the old file or the new one, never a truncated one.
* :func:`provenance_attributes` gives the CF global attributes (Conventions,
  history, source with the package version) and every run parameter, plus
  ``saltation_file_kind``, which lets :func:`check_output_path` refuse to write
  one command's file over another's.
* :func:`check_output_dir` does for an output folder (``reproduce --out``) what
  :func:`check_output_path` does for a file; :func:`write_text_atomic` writes
  reports; :func:`progress_enabled` is the one rule for progress bars (stderr is
  a terminal and not ``--quiet``).
* A write that fails (full disk, a file-size limit, a folder removed) raises
  one :class:`OSError` naming the file, leaves the old file as it was and no
  temporary file behind. NetCDF files and figures are built in memory and then
  written with plain file I/O, so the HDF5 library never sees a failed write
  (it cannot close such a file cleanly, and h5py then crashes the interpreter
  at exit).
* :func:`output_lock` holds an advisory lock on an output folder for one run
  (``reproduce``, a sweep): a second run into the same folder is refused at
  once (:class:`OutputInUseError`, a ValueError: exit status 2, nothing
  written) with the pid and command line of the run that holds it. The lock
  dies with its process, also on ``kill -9``.
* :func:`remove_stale_temporaries` removes the temporary files of writes that a
  kill interrupted (only names of :func:`atomic_path`'s pattern).

A new command that writes files (``saltation lattice``, the 2D commands) needs
only: ``check_output_path(out, option="--out", kind="<command>", overwrite=...)``
for each file before any work, ``provenance_attributes(..., kind="<command>")``
on its dataset, and :func:`write_dataset` / :func:`save_figure_atomic` to write.

One concept per module: ``_formats`` (suffixes, signatures, the NetCDF engine),
``_paths`` (the checks before any work), ``_temporaries`` (their names, exclusive
creation, stale ones), ``_atomic`` (the writes), ``_lock`` (one run per folder),
``_owned`` (the folder's record of its files), ``_provenance`` (the CF attributes)
and ``_progress``. This package re-exports their names.
"""

from __future__ import annotations

from ._atomic import (
    atomic_path,
    save_animation_atomic,
    save_figure_atomic,
    write_dataset,
    write_text_atomic,
)
from ._atomic import ffmpeg_path as ffmpeg_path  # the CLI's check for MP4 before any work
from ._formats import ANIMATION_SUFFIXES, FIGURE_SUFFIXES, KIND_ATTRIBUTE, NETCDF_ENGINE
from ._formats import NAME_MAX as NAME_MAX  # the limit a temporary file's name keeps within
from ._lock import LOCK_NAME, OutputInUseError, output_lock
from ._owned import MANIFEST_NAME, OwnedFolder, check_owned_folder
from ._paths import check_output_dir, check_output_path, file_kind
from ._progress import progress_enabled
from ._provenance import CF_CONVENTIONS, attribute_value, provenance_attributes, text_value
from ._provenance import package_version as package_version  # the report's and the study's version line
from ._temporaries import (
    TEMPORARY_PATTERN,
    TEMPORARY_PREFIX,
    create_exclusive,
    is_temporary,
    remove_stale_temporaries,
    remove_stale_zarr_temporaries,
)

__all__ = [
    "CF_CONVENTIONS",
    "NETCDF_ENGINE",
    "check_output_path",
    "write_dataset",
    "save_figure_atomic",
    "provenance_attributes",
    "attribute_value",
    "atomic_path",
    "check_output_dir",
    "write_text_atomic",
    "save_animation_atomic",
    "progress_enabled",
    "file_kind",
    "output_lock",
    "OutputInUseError",
    "remove_stale_temporaries",
    "remove_stale_zarr_temporaries",
    "LOCK_NAME",
    "MANIFEST_NAME",
    "OwnedFolder",
    "check_owned_folder",
    "create_exclusive",
    "is_temporary",
    "text_value",
    "TEMPORARY_PATTERN",
    "TEMPORARY_PREFIX",
    "KIND_ATTRIBUTE",
    "FIGURE_SUFFIXES",
    "ANIMATION_SUFFIXES",
]
