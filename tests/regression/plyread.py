"""An independent reader for molten's PLY cache frames (header parsed by hand, stdlib only)."""
import struct

_TYPES = {"float": "f", "float32": "f", "double": "d", "float64": "d", "uint": "I", "uint32": "I",
          "int": "i", "int32": "i", "uchar": "B", "uint8": "B"}


def read_ply(path):
    """Returns (columns, count, comments) with columns as {name: list of values}."""
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ValueError(f"{path}: not a PLY file")
        props, count, comments, fmt_line = [], None, [], None
        while True:
            line = f.readline().decode("ascii").strip()
            words = line.split()
            if words[0] == "format":
                fmt_line = words[1]
            elif words[0] == "comment":
                comments.append(line[len("comment "):])
            elif words[0] == "element":
                count = int(words[2])
            elif words[0] == "property":
                props.append((words[2], _TYPES[words[1]]))
            elif words[0] == "end_header":
                break
        if fmt_line != "binary_little_endian":
            raise ValueError(f"{path}: format {fmt_line}")
        record = "<" + "".join(t for _, t in props)
        size = struct.calcsize(record)
        data = f.read()
        if len(data) != size * count:
            raise ValueError(f"{path}: {len(data)} bytes of data, expected {size * count}")
        columns = {name: [] for name, _ in props}
        for values in struct.iter_unpack(record, data):
            for (name, _), v in zip(props, values):
                columns[name].append(v)
        return columns, count, comments
