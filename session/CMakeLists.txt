# The session engine (history, undo, redo), the one session-file codec, reports and
# selection export: what `sketchbone run`, the viewer and the examples share.
add_library(sketchbone_session
  codec.cpp
  pick.cpp
  report.cpp
  run.cpp
  selection_export.cpp
  session.cpp
)
add_library(sketchbone::session ALIAS sketchbone_session)
target_compile_options(sketchbone_session PRIVATE ${SKETCHBONE_WARNINGS})
# nlohmann_json stays private: the codec's public header speaks typed steps and text.
target_link_libraries(sketchbone_session
  PUBLIC sketchbone::deform
  PRIVATE nlohmann_json::nlohmann_json)
