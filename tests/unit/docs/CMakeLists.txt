# The docs against the tree: docs/architecture.md's layout lists every core library and plugin, with the
# libraries each folder builds and the kinds each plugin provides; the SDK and ABI versions the pages name.
trident_add_test(architecture_doc_test LABEL unit SOURCES architecture_doc_test.cpp LIBS trident_sdk)
