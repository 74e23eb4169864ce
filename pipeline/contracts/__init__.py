"""File contracts between the stages (docs/data-contracts.md): one reader/writer module per file.

Every file carries ``format``, ``version``, the scene text, the package version, the git commit and start/end
times as HDF5 root attributes. Writers are atomic (temporary file, then rename); readers refuse a wrong format,
a wrong version, an unfinished or truncated file with :class:`ContractError`.
"""
from .common import ContractError, atomic_h5, open_contract, write_provenance, read_provenance

__all__ = ["ContractError", "atomic_h5", "open_contract", "write_provenance", "read_provenance"]
