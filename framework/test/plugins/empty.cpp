// A shared library that is not a tipflow plugin at all.
extern "C" int tipflow_test_not_a_plugin() { return 0; }
