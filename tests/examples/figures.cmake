# The docs-figures check (tests/docs), when it cannot live in tests/CMakeLists.txt (included from CMakeLists.txt).
