# Pipeline stages, each linking only the stages below it:
#   core -> field -> geometry -> synth -> bake -> eval -> validate -> audit -> app -> tools/adf
# (app: the jobs of the commands, which tools/adf declares as options and runs)
adf_module(core
  PUBLIC_DEPS Eigen3::Eigen TBB::tbb
  PRIVATE_DEPS OpenImageIO::OpenImageIO ZLIB::ZLIB nlohmann_json::nlohmann_json)
adf_module(field
  PUBLIC_DEPS adf::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
adf_module(geometry
  PUBLIC_DEPS adf::core adf::field
  PRIVATE_DEPS embree OpenMeshCore OpenMeshTools CGAL::CGAL)
adf_module(synth
  PUBLIC_DEPS adf::core adf::geometry
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
adf_module(bake
  PUBLIC_DEPS adf::core adf::field adf::geometry
  PRIVATE_DEPS OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
adf_module(eval
  PUBLIC_DEPS adf::core adf::bake
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
adf_module(validate
  PUBLIC_DEPS adf::core adf::field adf::geometry adf::bake
  PRIVATE_DEPS adf::opencv_video nlohmann_json::nlohmann_json)
adf_module(audit
  PUBLIC_DEPS adf::core adf::geometry adf::bake adf::eval
  PRIVATE_DEPS adf::validate OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
adf_module(app
  PUBLIC_DEPS adf::core adf::field adf::geometry adf::bake adf::validate nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)
