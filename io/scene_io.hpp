#pragma once
// Scene files: JSON with "format": "laxray.scene/1", documented by scenarios/scene.schema.json.
// Writing then reading gives the same scene exactly (doubles are printed round-trip).
#include <string>

#include "laxray/engine/scene.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

constexpr const char* kSceneFormat = "laxray.scene/1";

Json scene_to_json(const Scene& scene);
// parse and validate (validate_scene); errors name the field, prefixed by `source`
Scene scene_from_json(const Json& json, const std::string& source = "scene");
Scene read_scene_file(const std::string& path);
// a scene file's text held in memory (what read_scene_file reads); errors name `source`
Scene read_scene_text(const std::string& text, const std::string& source = "scene");
void write_scene_file(const Scene& scene, const std::string& path);

// camera and shelf blocks are shared with other files (observations, set-ups)
Json camera_to_json(const Camera& camera);
Camera camera_from_json(const Json& json, const std::string& path);
Json shelf_to_json(const Shelf& shelf);
Shelf shelf_from_json(const Json& json, const std::string& path);

}  // namespace laxray
