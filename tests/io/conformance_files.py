#!/usr/bin/python3
"""Writes the reader conformance suite's files into a folder (argv[1]) with a table of them.

Every good file is made from a known array by the ecosystem's own writers (nibabel for
NIfTI-1/-2, pydicom for DICOM) or, for NRRD and MetaImage, byte by byte after their
specifications, over pixel type x byte order x encoding x orientation (axial, flipped,
oblique). For each, cases.json gives the geometry the writer's library reports (LPS: dims,
spacing, origin, direction with column c = index axis c) and the values, the array itself
as float64 in <name>[.v<volume>].expected (x fastest), after the file's scaling. Broken variants carry
the text their refusal must contain. Run by tests/io/reader_conformance_test.cpp.
"""
import bz2
import gzip
import json
import os
import sys
import zlib

import numpy as np

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
cases = []

DIMS = (4, 5, 6)
TYPES = ["u1", "i1", "u2", "i2", "u4", "i4", "u8", "i8", "f4", "f8"]


def values_of(code, shape, seed):
    """Values that fill each byte of the type (so a swapped or shifted byte shows)."""
    n = int(np.prod(shape))
    rng = np.random.default_rng(seed)
    t = np.dtype(code)
    if t.kind == "f":
        v = rng.normal(0, 1000, n)
    else:
        info = np.iinfo(t)
        lo, hi = max(info.min, -(2**52)), min(info.max, 2**52)  # exact in float64
        v = rng.integers(lo, hi, n, endpoint=True, dtype=np.int64 if t.kind == "i" or t.itemsize < 8 else np.uint64)
    return v.astype(t).reshape(shape, order="F")  # x fastest


def rotation(deg_z, deg_y):
    a, b = np.radians(deg_z), np.radians(deg_y)
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    return rz @ ry


SPACING = np.array([0.75, 1.25, 2.5])
ORIENTATIONS = {  # direction matrices (LPS or RAS, as each format's space), columns = index axes
    "axial": np.eye(3),
    "flipped": np.diag([-1.0, 1.0, -1.0]),
    "oblique": rotation(30, 20),
}


def geometry_lps(direction_lps, spacing, origin_lps, dims):
    return {"dims": list(dims), "spacing": [float(s) for s in spacing], "origin": [float(o) for o in origin_lps],
            "direction": [float(x) for x in np.asarray(direction_lps).reshape(9)]}


def add_good(name, array, geometry, scale=(1.0, 0.0), volume=None, extra=None):
    expected = array.astype(np.float64) * scale[0] + scale[1]
    suffix = "" if volume is None else f".v{volume}"
    expected.reshape(-1, order="F").astype("<f8").tofile(os.path.join(out, name + suffix + ".expected"))
    case = {"file": name, "geometry": geometry, "integer": bool(array.dtype.kind in "iu" and scale == (1.0, 0.0))}
    if volume is not None:
        case["volume"] = volume
    case.update(extra or {})
    cases.append(case)


def add_bad(name, message, volume=None):
    case = {"file": name, "refused": message}
    if volume is not None:
        case["volume"] = volume
    cases.append(case)


RAS_TO_LPS = np.diag([-1.0, -1.0, 1.0])

# ---------------------------------------------------------------- NIfTI (nibabel)
import nibabel as nib  # noqa: E402


def nifti_affine(direction, origin):
    a = np.eye(4)
    a[:3, :3] = direction * SPACING
    a[:3, 3] = origin
    return a


def nibabel_geometry(img, dims):
    """The geometry nibabel reports (its best affine), in LPS."""
    aff = img.affine
    m = RAS_TO_LPS @ aff[:3, :3]
    spacing = np.linalg.norm(m, axis=0)
    return geometry_lps(m / spacing, spacing, RAS_TO_LPS @ aff[:3, 3], dims)


seed = 0
for version, Image in ((1, nib.Nifti1Image), (2, nib.Nifti2Image)):
    for ti, code in enumerate(TYPES):
        for order in "<>":
            for gz in (False, True):
                orient = list(ORIENTATIONS)[(ti + (order == ">") + 2 * gz) % 3]
                seed += 1
                data = values_of(code, DIMS, seed)
                Header = nib.Nifti1Header if version == 1 else nib.Nifti2Header
                img = Image(data, nifti_affine(ORIENTATIONS[orient], [10.5, -20.25, 30.0]),
                            header=Header(endianness=order), dtype=np.dtype(code))
                assert img.header.endianness == order
                name = f"nifti{version}_{code}_{'be' if order == '>' else 'le'}_{orient}.nii" + (".gz" if gz else "")
                nib.save(img, os.path.join(out, name))
                back = nib.load(os.path.join(out, name))
                assert np.array_equal(np.asanyarray(back.dataobj), data)
                add_good(name, data, nibabel_geometry(back, DIMS))

# The qform and sform rules: qform only; sform only; both, different (the sform rules).
for version, Image in ((1, nib.Nifti1Image), (2, nib.Nifti2Image)):
    data = values_of("i2", DIMS, 99)
    for rule in ("qform", "sform", "both"):
        img = Image(data, None)
        q = nifti_affine(ORIENTATIONS["oblique"], [1, 2, 3])
        s = nifti_affine(ORIENTATIONS["flipped"], [-4, 5, -6])
        if rule in ("qform", "both"):
            img.set_qform(q, code=1)
        else:
            img.set_qform(None, code=0)
        if rule in ("sform", "both"):
            img.set_sform(s, code=2)
        else:
            img.set_sform(None, code=0)
        if rule == "sform":
            img.header.set_zooms((1, 1, 1))  # pixdim not the sform's lengths: the sform rules (nibabel)
        name = f"nifti{version}_{rule}.nii"
        nib.save(img, os.path.join(out, name))
        add_good(name, data, nibabel_geometry(nib.load(os.path.join(out, name)), DIMS))

# Scaled values (scl_slope, scl_inter), and a 4-D file read by volume.
for version, Image in ((1, nib.Nifti1Image), (2, nib.Nifti2Image)):
    raw = values_of("i2", DIMS, 7)
    img = Image(raw, nifti_affine(np.eye(3), [0, 0, 0]))
    plain = os.path.join(out, f"nifti{version}_scaled.nii")
    nib.save(img, plain)
    # nibabel chooses its own scaling when it writes: set scl_slope 2, scl_inter -1024 in place.
    blob = bytearray(open(plain, "rb").read())
    if version == 1:
        blob[112:120] = np.array([2.0, -1024.0], "<f4").tobytes()
    else:
        blob[176:192] = np.array([2.0, -1024.0], "<f8").tobytes()
    os.remove(plain)
    name = f"nifti{version}_scaled.nii.gz"
    open(os.path.join(out, name), "wb").write(gzip.compress(bytes(blob)))
    back = nib.load(os.path.join(out, name))
    slope, inter = back.dataobj.slope, back.dataobj.inter  # (the image's header is reset on load)
    assert (slope, inter) == (2.0, -1024.0)
    stored = np.asanyarray(back.dataobj.get_unscaled())
    assert np.array_equal(stored, raw)
    add_good(name, stored, nibabel_geometry(back, DIMS), scale=(float(slope), float(inter)))
    four = values_of("f4", DIMS + (3,), 8)
    img = Image(four, nifti_affine(ORIENTATIONS["oblique"], [5, 6, 7]))
    name = f"nifti{version}_4d.nii"
    nib.save(img, os.path.join(out, name))
    g = nibabel_geometry(nib.load(os.path.join(out, name)), DIMS)
    add_good(name, four[..., 0], g, extra={"sizes": list(DIMS) + [3], "note": "is 4-D (4 x 5 x 6 x 3)"})
    add_good(name, four[..., 2], g, volume=2, extra={"sizes": list(DIMS) + [3]})
    add_bad(name, "--volume 3: " + os.path.join(out, name) + " holds 3 volumes (4 x 5 x 6 x 3): pass --volume 0 to 2",
            volume=3)

# Broken NIfTI: cut, longer, an RGB datatype, a bad dim[0].
good = os.path.join(out, "base_nifti.nii")
nib.save(nib.Nifti1Image(values_of("i2", DIMS, 3), nifti_affine(np.eye(3), [0, 0, 0])), good)
blob = open(good, "rb").read()
open(os.path.join(out, "bad_nifti_cut.nii"), "wb").write(blob[:-7])
add_bad("bad_nifti_cut.nii", "its voxel data holds 233 bytes where its header promises 240 (120 values of int16, after "
        "vox_offset 352): the data ends early")
open(os.path.join(out, "bad_nifti_long.nii"), "wb").write(blob + b"\0\0\0\0")
add_bad("bad_nifti_long.nii", "holds 244 bytes where its header promises 240 (120 values of int16, after vox_offset 352): "
        "more data than the header describes")
open(os.path.join(out, "bad_nifti_cut.nii.gz"), "wb").write(gzip.compress(blob)[:-30])
add_bad("bad_nifti_cut.nii.gz", "its compressed stream is cut off before its end")
rgb = bytearray(blob)
rgb[70:72] = np.int16(128).tobytes()
open(os.path.join(out, "bad_nifti_rgb.nii"), "wb").write(bytes(rgb))
add_bad("bad_nifti_rgb.nii", "its NIfTI-1 header's datatype is 128 (RGB colour), which skelnav does not read")
srow = bytearray(blob)
srow[254:256] = np.int16(1).tobytes()
srow[280:284] = np.float32(np.inf).tobytes()
open(os.path.join(out, "bad_nifti_srow.nii"), "wb").write(bytes(srow))
add_bad("bad_nifti_srow.nii", "its NIfTI header's srow_x[0] is inf")
dim0 = bytearray(blob)
dim0[40:42] = np.int16(9).tobytes()
open(os.path.join(out, "bad_nifti_dim0.nii"), "wb").write(bytes(dim0))
add_bad("bad_nifti_dim0.nii", "its NIfTI-1 header's dim[0] is 9, where a NIfTI file has 1 to 7 dimensions")

# ---------------------------------------------------------------- NRRD (teem's specification)
NRRD_TYPES = {"u1": "uint8", "i1": "int8", "u2": "uint16", "i2": "int16", "u4": "uint32", "i4": "int32",
              "u8": "uint64", "i8": "int64", "f4": "float", "f8": "double"}


def vec(v):
    return "(" + ",".join(repr(float(x)) for x in v) + ")"


def nrrd_header(code, order, encoding, direction, origin, dims=DIMS, extra=""):
    dirs = " ".join(vec(direction[:, c] * SPACING[c]) for c in range(3))
    return (f"NRRD0004\n# made by skelnav's conformance suite\ntype: {NRRD_TYPES[code]}\ndimension: {len(dims)}\n"
            f"space: left-posterior-superior\nsizes: {' '.join(map(str, dims))}\nspace directions: {dirs}"
            + (" none" * (len(dims) - 3)) + "\n"
            f"space origin: {vec(origin)}\nendian: {'big' if order == '>' else 'little'}\nencoding: {encoding}\n{extra}")


def nrrd_payload(data, code, order, encoding):
    raw = data.astype(np.dtype(code).newbyteorder(order)).tobytes(order="F")
    if encoding == "raw":
        return raw
    if encoding == "gzip":
        return gzip.compress(raw)
    if encoding == "bzip2":
        return bz2.compress(raw)
    if encoding == "hex":
        return "\n".join(raw.hex()[i:i + 64] for i in range(0, 2 * len(raw), 64)).encode() + b"\n"
    flat = data.reshape(-1, order="F")
    return (" ".join(repr(float(v)) if np.dtype(code).kind == "f" else str(int(v)) for v in flat) + "\n").encode()


ENCODINGS = ["raw", "gzip", "bzip2", "ascii", "hex"]
for ti, code in enumerate(TYPES):
    for order in "<>":
        for ei, encoding in enumerate(ENCODINGS):
            if encoding == "ascii" and order == ">":
                continue  # (text has no byte order)
            orient = list(ORIENTATIONS)[(ti + ei + (order == ">")) % 3]
            seed += 1
            data = values_of(code, DIMS, seed)
            origin = np.array([-3.5, 7.25, 11.0])
            name = f"nrrd_{code}_{'be' if order == '>' else 'le'}_{encoding}_{orient}.nrrd"
            with open(os.path.join(out, name), "wb") as f:
                f.write(nrrd_header(code, order, encoding, ORIENTATIONS[orient], origin).encode() + b"\n")
                f.write(nrrd_payload(data, code, order, encoding))
            add_good(name, data, geometry_lps(ORIENTATIONS[orient], SPACING, origin, DIMS))

# Detached headers: a gzip data file, a line skip and a byte skip, a NIfTI as data file.
data = values_of("i2", DIMS, 1234)
raw = data.astype("<i2").tobytes(order="F")
open(os.path.join(out, "detached.raw.gz"), "wb").write(gzip.compress(raw))
open(os.path.join(out, "detached.nhdr"), "w").write(
    nrrd_header("i2", "<", "gzip", np.eye(3), [0, 0, 0], extra="data file: detached.raw.gz\n"))
add_good("detached.nhdr", data, geometry_lps(np.eye(3), SPACING, [0, 0, 0], DIMS))
# A gzip data file of two members (as pigz --independent or concatenated .gz files give): one stream.
open(os.path.join(out, "members.raw.gz"), "wb").write(gzip.compress(raw[:101]) + gzip.compress(raw[101:]))
open(os.path.join(out, "members.nhdr"), "w").write(
    nrrd_header("i2", "<", "gzip", np.eye(3), [0, 0, 0], extra="data file: members.raw.gz\n"))
add_good("members.nhdr", data, geometry_lps(np.eye(3), SPACING, [0, 0, 0], DIMS))
open(os.path.join(out, "skips.raw"), "wb").write(b"line one\nline two\n" + b"XYZ" + raw)
open(os.path.join(out, "skips.nhdr"), "w").write(
    nrrd_header("i2", "<", "raw", np.eye(3), [0, 0, 0], extra="line skip: 2\nbyte skip: 3\ndata file: skips.raw\n"))
add_good("skips.nhdr", data, geometry_lps(np.eye(3), SPACING, [0, 0, 0], DIMS))
open(os.path.join(out, "tail.raw"), "wb").write(b"some header of 25 bytes.." + raw)
open(os.path.join(out, "tail.nhdr"), "w").write(
    nrrd_header("i2", "<", "raw", np.eye(3), [0, 0, 0], extra="byte skip: -1\ndata file: tail.raw\n"))
add_good("tail.nhdr", data, geometry_lps(np.eye(3), SPACING, [0, 0, 0], DIMS))
nib.save(nib.Nifti1Image(data, np.eye(4)), os.path.join(out, "payload.nii.gz"))
open(os.path.join(out, "nifti_payload.nhdr"), "w").write(
    nrrd_header("i2", "<", "gzip", np.eye(3), [0, 0, 0], extra="byte skip: 352\ndata file: payload.nii.gz\n"))
add_good("nifti_payload.nhdr", data, geometry_lps(np.eye(3), SPACING, [0, 0, 0], DIMS))
# A 4-D NRRD (x, y, z, time).
four = values_of("u2", DIMS + (2,), 77)
with open(os.path.join(out, "nrrd_4d.nrrd"), "wb") as f:
    f.write(nrrd_header("u2", "<", "raw", np.eye(3), [1, 2, 3], dims=DIMS + (2,),
                        extra="kinds: domain domain domain time\n").encode() + b"\n")
    f.write(four.astype("<u2").tobytes(order="F"))
add_good("nrrd_4d.nrrd", four[..., 0], geometry_lps(np.eye(3), SPACING, [1, 2, 3], DIMS),
         extra={"sizes": list(DIMS) + [2], "note": "is 4-D (4 x 5 x 6 x 2)"})
add_good("nrrd_4d.nrrd", four[..., 1], geometry_lps(np.eye(3), SPACING, [1, 2, 3], DIMS), volume=1,
         extra={"sizes": list(DIMS) + [2]})


def bad_nrrd(name, header_extra, payload, message, encoding="raw"):
    with open(os.path.join(out, name), "wb") as f:
        f.write(nrrd_header("i2", "<", encoding, np.eye(3), [0, 0, 0], extra=header_extra).encode() + b"\n" + payload)
    add_bad(name, message)


bad_nrrd("bad_nrrd_long.nrrd", "", raw + b"\0\0",
         "its voxel data holds 242 bytes where its header promises 240 (120 values of int16): more data than the header describes")
bad_nrrd("bad_nrrd_short.nrrd", "", raw[:-2], "its voxel data holds 238 bytes where its header promises 240 (120 values of int16): the data ends early")
bad_nrrd("bad_nrrd_gzip_cut.nrrd", "", gzip.compress(raw)[:-12], "its compressed stream is cut off before its end", "gzip")
damaged = bytearray(gzip.compress(raw))
damaged[-8] ^= 0x01  # the member's CRC-32
bad_nrrd("bad_nrrd_gzip_crc.nrrd", "", bytes(damaged), "its compressed voxel data is corrupt at compressed byte", "gzip")
bad_nrrd("bad_nrrd_gzip_trailing.nrrd", "", gzip.compress(raw) + b"12345",
         "its compressed voxel data is followed by 5 bytes that are not compressed data", "gzip")
bad_nrrd("bad_nrrd_gzip_long.nrrd", "", gzip.compress(raw + b"\0" * 4),
         "its voxel data (after decompression) holds 244 bytes where its header promises 240", "gzip")
bad_nrrd("bad_nrrd_bzip2_short.nrrd", "", bz2.compress(raw[:100]),
         "its voxel data (after decompression) holds 100 bytes where its header promises 240", "bzip2")
bad_nrrd("bad_nrrd_byteskip.nrrd", "byte skip: -5\n", raw, "its NRRD field 'byte skip: -5' is not a byte count")
bad_nrrd("bad_nrrd_byteskip_gzip.nrrd", "byte skip: -1\n", gzip.compress(raw),
         "its NRRD field 'byte skip: -1' (the data are the file's last bytes) is allowed only with raw encoding, not gzip", "gzip")
bad_nrrd("bad_nrrd_encoding.nrrd", "", raw, "its NRRD field 'encoding: zip' is not a NRRD encoding skelnav reads", "zip")
bad_nrrd("bad_nrrd_ascii.nrrd", "", b"1 2 3 x4 " + b"5 " * 116, "value 3 of its ascii voxel data, \"x4\", is not a int16 number", "ascii")
bad_nrrd("bad_nrrd_ascii_short.nrrd", "", b"1 2 3\n", "its voxel data holds 3 numbers where its header promises 120", "ascii")
bad_nrrd("bad_nrrd_hex.nrrd", "", raw.hex()[:-1].encode(), "its hex voxel data has an odd number of digits", "hex")
open(os.path.join(out, "bad_nifti_payload.nhdr"), "w").write(
    nrrd_header("i2", "<", "gzip", np.eye(3), [0, 0, 0], extra="data file: payload.nii.gz\n"))
add_bad("bad_nifti_payload.nhdr", "(data file payload.nii.gz): its voxel data (after decompression) holds 592 bytes where "
        "its header promises 240 (120 values of int16): more data than the header describes")
os.mkfifo(os.path.join(out, "fifo.raw"))
open(os.path.join(out, "bad_fifo.nhdr"), "w").write(
    nrrd_header("i2", "<", "raw", np.eye(3), [0, 0, 0], extra="data file: fifo.raw\n"))
add_bad("bad_fifo.nhdr", "fifo.raw is not a regular file (a pipe, device or folder)")

# ---------------------------------------------------------------- MetaImage (its specification)
MET_TYPES = {"u1": "MET_UCHAR", "i1": "MET_CHAR", "u2": "MET_USHORT", "i2": "MET_SHORT", "u4": "MET_UINT",
             "i4": "MET_INT", "u8": "MET_ULONG_LONG", "i8": "MET_LONG_LONG", "f4": "MET_FLOAT", "f8": "MET_DOUBLE"}


def mha_header(code, order, compressed, direction, origin, extra=""):
    return ("ObjectType = Image\nNDims = 3\nBinaryData = True\n"
            f"BinaryDataByteOrderMSB = {'True' if order == '>' else 'False'}\n"
            f"CompressedData = {'True' if compressed else 'False'}\n"
            f"TransformMatrix = {' '.join(repr(float(x)) for x in direction.T.reshape(9))}\n"
            f"Offset = {' '.join(repr(float(x)) for x in origin)}\n"
            f"ElementSpacing = {' '.join(repr(float(x)) for x in SPACING)}\n"
            f"DimSize = {' '.join(map(str, DIMS))}\n{extra}ElementType = {MET_TYPES[code]}\nElementDataFile = LOCAL\n")


for ti, code in enumerate(TYPES):
    for order in "<>":
        for compressed in (False, True):
            orient = list(ORIENTATIONS)[(ti + (order == ">") + compressed) % 3]
            seed += 1
            data = values_of(code, DIMS, seed)
            raw = data.astype(np.dtype(code).newbyteorder(order)).tobytes(order="F")
            name = f"meta_{code}_{'be' if order == '>' else 'le'}_{'zlib' if compressed else 'raw'}_{orient}.mha"
            with open(os.path.join(out, name), "wb") as f:
                f.write(mha_header(code, order, compressed, ORIENTATIONS[orient], [2, -3, 4]).encode())
                f.write(zlib.compress(raw) if compressed else raw)
            add_good(name, data, geometry_lps(ORIENTATIONS[orient], SPACING, [2, -3, 4], DIMS))
raw = values_of("i2", DIMS, 5).astype("<i2").tobytes(order="F")
with open(os.path.join(out, "bad_meta_long.mha"), "wb") as f:
    f.write(mha_header("i2", "<", False, np.eye(3), [0, 0, 0]).encode() + raw + b"\0\0")
add_bad("bad_meta_long.mha", "holds 242 bytes where its header promises 240 (120 values of int16): more data than the header describes")
with open(os.path.join(out, "bad_meta_zlib_short.mha"), "wb") as f:
    f.write(mha_header("i2", "<", True, np.eye(3), [0, 0, 0]).encode() + zlib.compress(raw[:-40]))
add_bad("bad_meta_zlib_short.mha", "its voxel data (after decompression) holds 200 bytes where its header promises 240")

# ---------------------------------------------------------------- DICOM (pydicom)
import pydicom  # noqa: E402
from pydicom.dataset import FileDataset, FileMetaDataset  # noqa: E402
from pydicom.uid import (CTImageStorage, ExplicitVRBigEndian, ExplicitVRLittleEndian, ImplicitVRLittleEndian,  # noqa: E402
                         MRImageStorage, RTDoseStorage, generate_uid)


def dicom_series(folder, syntax, modality, code, orient, rescale=(1.0, 0.0), dose=None, frames=False, size=(5, 3, 4)):
    """A series of 4 slices of 5 columns x 3 rows (one multi-frame file for an RT dose)."""
    os.makedirs(os.path.join(out, folder))
    nx, ny, nz = size
    direction = ORIENTATIONS[orient]
    row, col, normal = direction[:, 0], direction[:, 1], direction[:, 2]
    spacing = (0.7, 0.5, 2.0)  # x (between columns), y (between rows), z
    origin = np.array([-10.0, 20.0, 30.0])
    rng = np.random.default_rng(len(cases))
    info = np.iinfo(code)
    stored = rng.integers(max(info.min, -3000), min(info.max, 3000 if dose is None else 2**31), (nz, ny, nx),
                          endpoint=True).astype(code)
    series, study = generate_uid(), generate_uid()
    klass = {"CT": CTImageStorage, "MR": MRImageStorage, "RTDOSE": RTDoseStorage}[modality]
    files = [(k, stored[k:k + 1]) for k in range(nz)] if not frames else [(0, stored)]
    for k, block in files:
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = klass
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = syntax
        ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
        ds.is_little_endian = syntax != ExplicitVRBigEndian
        ds.is_implicit_VR = syntax == ImplicitVRLittleEndian
        ds.SOPClassUID, ds.SOPInstanceUID = klass, meta.MediaStorageSOPInstanceUID
        ds.Modality, ds.SeriesInstanceUID, ds.StudyInstanceUID, ds.PatientName = modality, series, study, "conformance"
        ds.Rows, ds.Columns, ds.SamplesPerPixel, ds.PhotometricInterpretation = ny, nx, 1, "MONOCHROME2"
        bits = np.dtype(code).itemsize * 8
        ds.BitsAllocated, ds.BitsStored, ds.HighBit = bits, bits, bits - 1
        ds.PixelRepresentation = 1 if np.dtype(code).kind == "i" else 0
        ds.PixelSpacing = [spacing[1], spacing[0]]  # row spacing (between rows), column spacing
        ds.ImageOrientationPatient = [float(x) for x in np.concatenate([row, col])]
        ds.ImagePositionPatient = [float(x) for x in origin + k * spacing[2] * normal]
        ds.SliceThickness = spacing[2]
        ds.InstanceNumber = k + 1
        ds.FrameOfReferenceUID = study + ".1"
        if dose is not None:
            ds.DoseGridScaling = dose
            ds.DoseUnits, ds.DoseType, ds.DoseSummationType = "GY", "PHYSICAL", "PLAN"
        elif modality == "CT" or rescale != (1.0, 0.0):
            ds.RescaleSlope, ds.RescaleIntercept = rescale
        if frames:
            ds.NumberOfFrames = nz
            ds.GridFrameOffsetVector = [k * spacing[2] for k in range(nz)]
            ds.FrameIncrementPointer = pydicom.tag.Tag(0x3004, 0x000C)
        ds.PixelData = block.astype(np.dtype(code).newbyteorder("<" if ds.is_little_endian else ">")).tobytes()
        ds.save_as(os.path.join(out, folder, f"slice{k}.dcm"), write_like_original=False)
    # What pydicom reads back, scaled as the standard says.
    back = [pydicom.dcmread(os.path.join(out, folder, f)) for f in sorted(os.listdir(os.path.join(out, folder)))]
    arr = np.concatenate([b.pixel_array.reshape(-1, ny, nx) for b in back]) if not frames else back[0].pixel_array
    assert np.array_equal(arr.reshape(stored.shape), stored)
    scale = (float(dose), 0.0) if dose is not None else rescale
    # Slices sorted along the normal (GDCM's order): the first one is the origin.
    order = np.argsort([np.dot(np.array(b.ImagePositionPatient, float), normal) for b in back]) if not frames else [0]
    volume = stored.transpose(2, 1, 0)  # (x, y, z), x fastest in Fortran order
    geometry = geometry_lps(direction, spacing, np.array(back[order[0]].ImagePositionPatient, float), (nx, ny, nz))
    add_good(folder, volume, geometry, scale=scale, extra={"values": {"CT": "HU", "RTDOSE": "Gy", "MR": "MR"}[modality]})


for syntax, tag in ((ExplicitVRLittleEndian, "le"), (ExplicitVRBigEndian, "be"), (ImplicitVRLittleEndian, "implicit")):
    dicom_series(f"dicom_ct_i2_{tag}_axial", syntax, "CT", "i2", "axial", rescale=(1.0, -1024.0))
    dicom_series(f"dicom_mr_u2_{tag}_oblique", syntax, "MR", "u2", "oblique", rescale=(2.0, 0.0))
    dicom_series(f"dicom_ct_i2_{tag}_flipped", syntax, "CT", "i2", "flipped", rescale=(1.0, -1024.0))
    dicom_series(f"dicom_dose_u4_{tag}", syntax, "RTDOSE", "u4", "axial", dose=1.5e-6, frames=True)
    dicom_series(f"dicom_ct_i4_{tag}_oblique", syntax, "CT", "i4", "oblique")
# Files without their meta header (no preamble, no "DICM"), little and big endian: GDCM, like
# pydicom, tells their encoding from the data set and reads them.
import shutil  # noqa: E402
for tag in ("le", "be"):
    source, folder = f"dicom_ct_i2_{tag}_axial", f"dicom_nometa_ct_i2_{tag}_axial"
    os.makedirs(os.path.join(out, folder))
    for f in sorted(os.listdir(os.path.join(out, source))):
        ds = pydicom.dcmread(os.path.join(out, source, f))
        ds.preamble = None
        ds.file_meta = FileMetaDataset()
        ds.save_as(os.path.join(out, folder, f), write_like_original=True)
    good_case = next(c for c in cases if c["file"] == source)
    shutil.copy(os.path.join(out, source + ".expected"), os.path.join(out, folder + ".expected"))
    cases.append(dict(good_case, file=folder))
# The same CT series re-encoded by GDCM's gdcmconv (libgdcm-tools): JPEG 2000, JPEG-LS, RLE and
# lossless JPEG read the same values (GDCM's defaults for 16-bit CT are lossless).
import subprocess  # noqa: E402
dicom_series("dicom_ct_i2_le_64x48", ExplicitVRLittleEndian, "CT", "i2", "flipped", rescale=(1.0, -1024.0),
             size=(64, 48, 3))  # (gdcmconv's JPEG 2000 encoder crashes on a 5 x 3 image)
for option, tag in (("--j2k", "j2k"), ("--jpegls", "jpegls"), ("--rle", "rle"), ("--jpeg", "jpeg")):
    source, folder = "dicom_ct_i2_le_64x48", f"dicom_{tag}_ct_i2_64x48"
    os.makedirs(os.path.join(out, folder))
    for f in sorted(os.listdir(os.path.join(out, source))):
        subprocess.run(["gdcmconv", option, os.path.join(out, source, f), os.path.join(out, folder, f)], check=True)
    shutil.copy(os.path.join(out, source + ".expected"), os.path.join(out, folder + ".expected"))
    cases.append(dict(next(c for c in cases if c["file"] == source), file=folder))
# Broken: a folder of no DICOM files; a slice cut short.
os.makedirs(os.path.join(out, "bad_dicom_none"))
open(os.path.join(out, "bad_dicom_none", "notes.txt"), "w").write("not a scan\n")
add_bad("bad_dicom_none", "no DICOM series found in folder")
shutil.copytree(os.path.join(out, "dicom_ct_i2_le_axial"), os.path.join(out, "bad_dicom_cut"))
cut = os.path.join(out, "bad_dicom_cut", "slice2.dcm")
blob = open(cut, "rb").read()
open(cut, "wb").write(blob[:-10])
add_bad("bad_dicom_cut", "its pixel data is truncated")

json.dump(cases, open(os.path.join(out, "cases.json"), "w"), indent=1)
print(len(cases), "cases")
