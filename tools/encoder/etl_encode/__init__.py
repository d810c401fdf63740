"""etl-encode: embeddings for ETL monitors from real images, videos and text.

The perception side of the project. Each module has one job:

- ``torch_legacy``: reads a legacy (pre-zip) PyTorch checkpoint without torch,
  through a restricted unpickler that builds nothing but numpy arrays;
- ``efficientnet``: builds EfficientNet-Lite0 as an ONNX graph from those weights;
- ``image``: runs any ONNX image model (size and normalisation configurable) on
  frames, and decodes videos and image folders into frames;
- ``text``: MiniLM-L6 sentence embeddings through ONNX Runtime;
- ``rosbag``: camera frames out of MCAP robot logs, embeddings back into them;
- ``npy``: writes ``.npy`` files the way ``etlc`` reads them.

``encode.py`` next to this package is the command line.
"""
