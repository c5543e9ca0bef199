# Reliability CLI cases: checkpoint and restart (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
