"""Converts the LDBN permutation tables (text, UTK layout) to the compact binary form the crate embeds.

Each input line ``Y*T + X`` of a tile of side T holds the in-cell offsets
``(u, v) = (phi(Y'), phi(X'))`` with phi the base-2 radical inverse on
log2(T) bits. The output stores, for every cell in the same order, the two
bytes ``Y' , X'`` (indices inside the tile, T <= 256). The script checks
that every value is exactly such a radical inverse and that within each
chunk of m rows (columns) the Y' (X') of one column (row) are a permutation
of that chunk, which is what keeps LDBN's stratification.

Usage: python scripts/ldbn_tables.py SHARED_LDBN_DIR crates/pointillist/data/ldbn
"""

import re
import sys
from pathlib import Path

import numpy as np


def bit_reverse(v: np.ndarray, bits: int) -> np.ndarray:
    r = np.zeros_like(v)
    for b in range(bits):
        r |= ((v >> b) & 1) << (bits - 1 - b)
    return r


def convert(src: Path, target: str, dst: Path) -> None:
    tile = int(re.search(r"tilesize_(\d+)", str(src)).group(1))
    chunk = int(re.search(r"chunksize_m(\d+)", src.name).group(1))
    bits = tile.bit_length() - 1
    a = np.loadtxt(src).reshape(-1, 2)
    assert a.shape[0] == tile * tile, (src, a.shape)
    q = np.round(a * tile).astype(np.int64)
    assert np.array_equal(q / tile, a), f"{src}: values are not multiples of 1/{tile}"
    g = q.reshape(tile, tile, 2)
    yp, xp = bit_reverse(g[:, :, 0], bits), bit_reverse(g[:, :, 1], bits)
    y = np.repeat(np.arange(tile)[:, None], tile, axis=1)
    x = y.T
    assert np.all(yp // chunk == y // chunk) and np.all(xp // chunk == x // chunk), src
    for c in range(0, tile, chunk):
        assert np.all(np.sort(yp[c : c + chunk, :], axis=0) == np.arange(c, c + chunk)[:, None]), src
        assert np.all(np.sort(xp[:, c : c + chunk], axis=1) == np.arange(c, c + chunk)[None, :]), src
    out = np.stack([yp, xp], axis=-1).astype(np.uint8)
    name = dst / f"{target}_t{tile:03d}_m{chunk:03d}.bin"
    name.write_bytes(out.tobytes())
    print(name, out.nbytes)


def main() -> None:
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    for folder, target in (("tables_BlueNoise", "bnot"), ("tables_Step", "step")):
        for f in sorted((src / folder).glob("tilesize_*/chunksize_m*.dat")):
            if f.name == "chunksize_m001.dat":
                continue  # the identity: computed, not stored
            convert(f, target, dst)


if __name__ == "__main__":
    main()
