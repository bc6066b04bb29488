# edge_max_detector
