"""Robot logs: camera frames out of an MCAP file, embeddings back into one.

MCAP is ROS 2's default bag format. Images come from a ``sensor_msgs/msg/Image``
or ``sensor_msgs/msg/CompressedImage`` topic (decoded with PyPI's
``mcap-ros2-support``); embeddings go out as ``std_msgs/msg/Float32MultiArray``
messages (ROS 2's standard array message, what ``etlc`` reads: its layout gives
the shape), each at the log time of the image it came from, so the monitor's
input sits beside the robot's other data and ``etlc`` places it in time.
"""

import numpy as np

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")

# The message definition a ROS 2 tool (or Foxglove) needs to decode the array:
# the type's own .msg text, then each type it uses, as `ros2 bag record` stores it.
FLOAT32_MULTI_ARRAY = "std_msgs/msg/Float32MultiArray"
FLOAT32_MULTI_ARRAY_MSGDEF = """MultiArrayLayout layout
float32[] data
================================================================================
MSG: std_msgs/MultiArrayLayout
MultiArrayDimension[] dim
uint32 data_offset
================================================================================
MSG: std_msgs/MultiArrayDimension
string label
uint32 size
uint32 stride
"""


def float32_multi_array(values, labels=None):
    """A ``std_msgs/msg/Float32MultiArray`` in little-endian CDR (what ROS 2
    writes): one layout dimension per axis of ``values`` (labelled
    ``labels``), then the floats, outermost axis first."""
    values = np.ascontiguousarray(values, dtype="<f4")
    shape = values.shape or (1,)
    labels = labels or [f"d{i}" for i in range(len(shape))]
    out = bytearray(b"\x00\x01\x00\x00")  # CDR, little endian

    def u32(v):
        out.extend(int(v).to_bytes(4, "little"))

    def pad():
        out.extend(b"\x00" * (-(len(out) - 4) % 4))

    u32(len(shape))
    for i, (label, size) in enumerate(zip(labels, shape)):
        text = label.encode() + b"\x00"
        u32(len(text))
        out.extend(text)
        pad()
        u32(size)
        u32(int(np.prod(shape[i:])))
    u32(0)  # data_offset
    u32(values.size)
    out.extend(values.tobytes())
    return bytes(out)


def image_rgb(schema_name, message):
    """A decoded image message as an RGB ``uint8`` array ``(h, w, 3)``."""
    import cv2

    if schema_name == "sensor_msgs/msg/CompressedImage":
        bgr = cv2.imdecode(np.frombuffer(bytes(message.data), np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"a CompressedImage ({message.format!r}) that does not decode")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    h, w, enc, step = message.height, message.width, message.encoding.lower(), message.step
    channels, dtype = {
        "rgb8": (3, np.uint8),
        "bgr8": (3, np.uint8),
        "rgba8": (4, np.uint8),
        "bgra8": (4, np.uint8),
        "mono8": (1, np.uint8),
        "8uc1": (1, np.uint8),
        "8uc3": (3, np.uint8),
        "mono16": (1, np.uint16),
        "16uc1": (1, np.uint16),
    }.get(enc, (None, None))
    if channels is None:
        raise ValueError(f"an Image with encoding {message.encoding!r} (known: rgb8, bgr8, rgba8, bgra8, mono8, mono16)")
    itemsize = np.dtype(dtype).itemsize
    data = bytes(message.data)
    if step < w * channels * itemsize or len(data) < step * h:
        raise ValueError(f"an Image of {len(data)} bytes, too few for {h} rows of step {step}")
    rows = np.frombuffer(data, np.uint8)[: step * h].reshape(h, step)[:, : w * channels * itemsize]
    order = ">" if message.is_bigendian else "<"
    pixels = rows.copy().view(np.dtype(dtype).newbyteorder(order)).reshape(h, w, channels)
    if itemsize == 2:
        pixels = (pixels >> 8).astype(np.uint8)  # mono16: the top byte
    if channels == 1:
        return np.repeat(pixels, 3, axis=2)
    if enc.startswith("bgr") or enc == "8uc3":
        pixels = pixels[:, :, 2::-1] if channels == 3 else pixels[:, :, [2, 1, 0]]
    return np.ascontiguousarray(pixels[:, :, :3])


def image_topics(reader):
    """``{topic: schema name}`` of the log's image topics."""
    summary = reader.get_summary()
    if summary is None:
        raise ValueError("the log has no summary section (was it cut short? `mcap recover` repairs it)")
    return {
        c.topic: summary.schemas[c.schema_id].name
        for c in summary.channels.values()
        if c.schema_id in summary.schemas and summary.schemas[c.schema_id].name in IMAGE_TYPES
    }


def choose_topic(reader, topic):
    """The image topic to encode: ``topic``, or the log's only image topic."""
    topics = image_topics(reader)
    if topic is not None:
        if topic not in topics:
            raise ValueError(f"no image topic {topic!r} in the log (its image topics: {', '.join(topics) or 'none'})")
        return topic
    if len(topics) != 1:
        raise ValueError(
            f"the log has {len(topics)} image topics ({', '.join(sorted(topics)) or 'none'}): choose one with --topic"
        )
    return next(iter(topics))


def encode_log(path, encode, topic=None, every=1, out_mcap=None, out_topic="/etl/z", progress=None):
    """Encodes the frames of an image topic of the MCAP log at ``path``.

    ``encode(rgb) -> embedding``. Keeps every ``every``-th image. Returns
    ``(embeddings (n, dim) float32, log times (n,) uint64 ns, topic)``. With
    ``out_mcap``, also writes a copy of the whole log with the embeddings on
    ``out_topic``, each at its image's log time.
    """
    from mcap.exceptions import McapError

    try:
        return _encode_log(path, encode, topic, every, out_mcap, out_topic, progress)
    except McapError as e:
        raise ValueError(f"{path}: not a readable MCAP log ({type(e).__name__}: {e})") from e


def _encode_log(path, encode, topic, every, out_mcap, out_topic, progress):
    from mcap.reader import make_reader
    from mcap.writer import Writer
    from mcap_ros2.decoder import DecoderFactory

    rows, times = [], []
    with open(path, "rb") as f:
        reader = make_reader(f)
        topic = choose_topic(reader, topic)
        decoders = DecoderFactory()
        writer = copy = None
        if out_mcap is not None:
            copy = open(out_mcap, "wb")
            writer = Writer(copy)
            header = reader.get_header()
            writer.start(profile=header.profile or "ros2", library="etl-encode")
            schema_ids, channel_ids = {}, {}
            array_schema = writer.register_schema(FLOAT32_MULTI_ARRAY, "ros2msg", FLOAT32_MULTI_ARRAY_MSGDEF.encode())
            array_channel = writer.register_channel(out_topic, "cdr", array_schema)
        decode = None
        seen = 0
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                if writer is not None:
                    if channel.id not in channel_ids:
                        sid = 0
                        if schema is not None:
                            if schema.id not in schema_ids:
                                schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
                            sid = schema_ids[schema.id]
                        channel_ids[channel.id] = writer.register_channel(
                            channel.topic, channel.message_encoding, sid, channel.metadata
                        )
                    writer.add_message(
                        channel_ids[channel.id], message.log_time, message.data, message.publish_time, message.sequence
                    )
                if channel.topic != topic:
                    continue
                seen += 1
                if (seen - 1) % every:
                    continue
                if decode is None:
                    decode = decoders.decoder_for(channel.message_encoding, schema)
                    if decode is None:
                        raise ValueError(f"topic {topic}: no ROS 2 decoder for {channel.message_encoding!r}")
                z = encode(image_rgb(schema.name, decode(message.data)))
                if writer is not None:
                    writer.add_message(
                        array_channel,
                        message.log_time,
                        float32_multi_array(z, ["dims"]),
                        message.publish_time,
                        len(rows),
                    )
                rows.append(z)
                times.append(message.log_time)
                if progress:
                    progress(len(rows))
        finally:
            if writer is not None:
                writer.finish()
                copy.close()
    if not rows:
        raise ValueError(f"topic {topic} has no messages")
    return np.stack(rows).astype(np.float32), np.asarray(times, dtype=np.uint64), topic


def timing(times):
    """A line about a log's frame times: how many, the median rate, the largest gap."""
    if len(times) < 2:
        return f"{len(times)} frame(s)"
    gaps = np.diff(times.astype(np.int64)) * 1e-9
    median = float(np.median(gaps))
    return (
        f"{len(times)} frames over {float(gaps.sum()):.2f} s: median gap {median * 1e3:.1f} ms "
        f"({1 / median:.2f} Hz), largest {float(gaps.max()) * 1e3:.1f} ms"
    )
