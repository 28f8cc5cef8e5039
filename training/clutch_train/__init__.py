"""Training of clutch's grasp networks on `clutch dataset` exports, and their ONNX export."""
