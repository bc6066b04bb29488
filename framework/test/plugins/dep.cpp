int tipflow_test_dep_value() { return 42; }
