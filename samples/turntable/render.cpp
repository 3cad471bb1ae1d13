#include "render.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include <reference.h>

#include <latticeskin/cli/cli.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/demo/image.h>

namespace latticeskin::turntable {

namespace {

// In the output folder: marks it as written by the turntable, so that a later run may remove
// the files it finds there.
constexpr const char* kMarker = ".latticeskin-turntable";
// With --anim all: the sheet of every clip, this many frames of each, evenly spread.
constexpr int kFramesPerClipRow = 8;
// Updates at a pass's first frame, the pose held, before it is rendered: a level of detail
// approaches its threshold over a few updates and a character looks at a quarter of its
// lattice per update (docs/refinement.md), so the first frame is refined as the loop's others
// are and a one-frame picture shows the settled refinement.
constexpr int kSettleUpdates = 32;

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// What a run writes besides the marker: report.json, frame-NNNN.png, contact-sheet.png and
// animation.webp, the last three also after a clip's prefix (clip_prefix) with --anim all.
bool is_output_file(const std::string& name) {
    if (name == "report.json") return true;
    std::size_t stem = 0;
    if (name.ends_with("contact-sheet.png")) {
        stem = name.size() - 17;
    } else if (name.ends_with("animation.webp")) {
        stem = name.size() - 14;
    } else if (name.size() >= 14 && name.ends_with(".png") &&
               name.compare(name.size() - 14, 6, "frame-") == 0 &&
               std::all_of(name.end() - 8, name.end() - 4,
                           [](char c) { return c >= '0' && c <= '9'; })) {
        stem = name.size() - 14;
    } else {
        return false;
    }
    if (stem == 0) return true;
    return name[stem - 1] == '-' &&
           std::all_of(name.begin(), name.begin() + static_cast<std::ptrdiff_t>(stem), [](char c) {
               return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_';
           });
}

// Creates the output folder, or empties what an earlier run wrote into it, or refuses a
// non-empty folder the turntable did not write; marks it as the turntable's. Returns what it
// removed, for the log (empty when nothing).
Result<std::string> prepare_output_folder(const std::filesystem::path& out) {
    std::error_code error;
    std::filesystem::create_directories(out, error);
    if (error)
        return io_error(out.string() + ": cannot create the output folder: " + error.message());
    if (access(out.c_str(), W_OK) != 0)
        return io_error(out.string() + ": the output folder is not writable");
    std::vector<std::filesystem::path> ours;
    bool empty = true;
    for (const std::filesystem::directory_entry& entry :
         std::filesystem::directory_iterator(out, error)) {
        empty = false;
        if (is_output_file(entry.path().filename().string())) ours.push_back(entry.path());
    }
    if (error)
        return io_error(out.string() + ": cannot list the output folder: " + error.message());
    if (!empty && !std::filesystem::exists(out / kMarker)) {
        return io_error(out.string() +
                        ": the output folder is not empty and was not written by "
                        "latticeskin-turntable (it has no " +
                        kMarker + "): choose another --out or empty it");
    }
    for (const std::filesystem::path& path : ours) {
        if (!std::filesystem::remove(path, error))
            return io_error(path.string() +
                            ": cannot remove an earlier run's file: " + error.message());
    }
    if (FILE* marker = std::fopen((out / kMarker).c_str(), "w")) {
        std::fputs("frames, contact sheets and report.json of latticeskin-turntable\n", marker);
        std::fclose(marker);
    } else {
        return io_error((out / kMarker).string() + ": cannot write");
    }
    if (ours.empty()) return std::string();
    return format(
        "removed %zu files of an earlier run (frame-NNNN.png, contact-sheet.png, report.json, "
        "animation.webp) from %s",
        ours.size(), out.c_str());
}

std::string frame_name(const std::string& prefix, int frame) {
    return prefix + format("frame-%04d.png", frame);
}

// A clip's file prefix with --anim all: its name with what is not a letter, digit, '-' or '_'
// as '_', then '-'; a clip without a name, or whose prefix an earlier clip took, by its index.
std::string clip_prefix(const std::string& name, std::uint32_t clip,
                        const std::vector<std::string>& taken) {
    std::string prefix;
    for (const char c : name) {
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                           (c >= '0' && c <= '9') || c == '-' || c == '_';
        prefix += plain ? c : '_';
    }
    if (prefix.empty() || std::find(taken.begin(), taken.end(), prefix + "-") != taken.end())
        prefix = format("clip%u", clip);
    return prefix + "-";
}

// The warnings of one model's import and set-up: printed as they come, kept for the report.
struct WarningLog {
    std::vector<std::string> messages;

    static void print(void* user, LogLevel level, std::string_view message) {
        std::fprintf(stderr, "latticeskin-turntable: %s: %.*s\n", to_string(level),
                     static_cast<int>(message.size()), message.data());
        if (level != LogLevel::info) static_cast<WarningLog*>(user)->messages.emplace_back(message);
    }
};

// The lattice path's deviation from the glTF's own linear blend skinning, frame by frame, as
// latticeskin-inspect --mode lattice against --mode lbs: the character's CPU deformation of
// every skinned primitive's own vertices (no refinement) against anim::ModelInstance::deform
// in the same pose, distances over the diagonal of the skinned vertices' bounds in the first
// measured frame (reference::Deviation, as the conformance figures).
class LatticeDeviation {
public:
    explicit LatticeDeviation(character::CharacterInstance& character)
        : character_(character), skinning_(character.asset().shared_model()) {}

    // The deviation of the character's current pose.
    Result<reference::Deviation> measure() {
        const anim::Model& model = character_.asset().model();
        skinning_.pose() = character_.animation().pose();
        skinning_.update_matrices();
        reference::Deviation deviation;
        std::size_t slot = 0;
        const bool first = reference_.empty();
        for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
            if (model.mesh_instances[i].skin < 0) continue;
            const anim::Mesh& mesh = model.meshes[model.mesh_instances[i].mesh];
            for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p, ++slot) {
                positions_.resize(mesh.primitives[p].positions.size());
                LATTICESKIN_RETURN_IF_ERROR(skinning_.deform(i, p, positions_));
                if (first) reference_.emplace_back();
                std::vector<glm::dvec3>& reference = reference_[slot];
                reference.assign(positions_.begin(), positions_.end());
                if (first) {
                    for (const glm::dvec3& q : reference) {
                        low_ = glm::min(low_, q);
                        high_ = glm::max(high_, q);
                    }
                }
            }
        }
        const double diagonal = glm::length(high_ - low_);
        if (slot == 0 || !(diagonal > 0.0)) return deviation;  // nothing skinned
        slot = 0;
        for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
            if (model.mesh_instances[i].skin < 0) continue;
            const anim::Mesh& mesh = model.meshes[model.mesh_instances[i].mesh];
            for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p, ++slot) {
                positions_.resize(mesh.primitives[p].positions.size());
                LATTICESKIN_RETURN_IF_ERROR(character_.deform(i, p, positions_));
                deviation.add(positions_, reference_[slot], diagonal);
            }
        }
        return deviation;
    }

private:
    character::CharacterInstance& character_;
    anim::ModelInstance skinning_;
    std::vector<std::vector<glm::dvec3>> reference_;  // per skinned primitive, this frame
    std::vector<glm::vec3> positions_;
    glm::dvec3 low_{1e300}, high_{-1e300};
};

// The refinement's work over a clip, summed over its frames (RefineStats of every lattice
// primitive).
struct RefineWork {
    std::uint64_t evaluated_nodes = 0, deformed_vertices = 0, splits = 0, merges = 0;
    std::uint32_t max_level = 0;
    int refining_frames = 0;

    void add(const character::CharacterInstance& character) {
        if (!character.refining()) return;
        ++refining_frames;
        for (std::uint32_t lp = 0; lp < character.asset().primitives().size(); ++lp) {
            const refine::RefineInstance* refinement = character.refinement(lp);
            if (refinement == nullptr) continue;
            const refine::RefineStats& stats = refinement->stats();
            evaluated_nodes += stats.evaluated_nodes;
            deformed_vertices += stats.deformed_vertices;
            splits += stats.splits;
            merges += stats.merges;
            max_level = std::max(max_level, stats.max_level);
        }
    }

    Json json() const {
        if (refining_frames == 0) return nullptr;
        return Json{{"refining_frames", refining_frames},
                    {"evaluated_nodes", evaluated_nodes},
                    {"deformed_vertices", deformed_vertices},
                    {"splits", splits},
                    {"merges", merges},
                    {"max_level", max_level}};
    }
};

Json triangle_range(std::uint32_t low, std::uint32_t high) {
    return Json{{"min", low}, {"max", high}};
}

Status write_report(const std::filesystem::path& path, const Json& report) {
    std::ofstream file(path);
    // Names from the file (clips, warnings) may not be UTF-8: replaced, not thrown over.
    file << report.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
    file.close();
    if (!file) return io_error(path.string() + ": cannot be written");
    return {};
}

// What rendering a model's clips found, for the report and the outcome.
struct Rendered {
    Json clips = Json::array();
    int frames = 0;
    std::uint32_t fewest = UINT32_MAX, most = 0;
    reference::Deviation deviation;
    bool measured = false;  // a character: the deviation and lattice fraction apply
    double lattice_fraction = 0.0;
    std::uint64_t past_tolerance = 0;
};

class ModelRun {
public:
    ModelRun(const std::filesystem::path& out, const RenderOptions& options, Gpu& gpu)
        : out_(out), options_(options), gpu_(gpu) {}

    Status run(demo::Scene& scene, Rendered& rendered) {
        auto* character = dynamic_cast<demo::CharacterScene*>(&scene);
        std::optional<LatticeDeviation> deviation;
        if (character) {
            deviation.emplace(character->instance());
            rendered.measured = true;
            rendered.lattice_fraction = character->instance().asset().lattice_vertex_fraction();
        }
        std::vector<std::uint32_t> clips;
        if (options_.all_clips) {
            for (std::uint32_t c = 0; c < scene.animation_count(); ++c)
                clips.push_back(c);
        } else {
            clips.push_back(scene.animation());
        }
        const std::vector<character::RefinementLod::Mode>& modes = options_.refine;
        const bool compared = modes.size() > 1;
        if (compared && character == nullptr)
            return invalid_argument("--refine with more than one mode needs a character");
        std::vector<std::string> prefixes;
        std::vector<demo::LabelledRow> rows;
        std::vector<std::vector<demo::Image>> passes;  // per mode, with several
        for (const character::RefinementLod::Mode mode : modes) {
            if (character)
                LATTICESKIN_RETURN_IF_ERROR(
                    character->set_refinement(mode, options_.refine_pixels));
            const std::string mode_prefix =
                compared ? std::string(demo::to_string(mode)) + "-" : std::string();
            for (const std::uint32_t clip : clips) {
                LATTICESKIN_RETURN_IF_ERROR(scene.select_animation(clip));
                const std::string name = scene.animation_name(clip);
                const std::string prefix =
                    mode_prefix +
                    (options_.all_clips ? clip_prefix(name, clip, prefixes) : std::string());
                prefixes.push_back(prefix);
                std::vector<demo::Image> frames;
                LATTICESKIN_RETURN_IF_ERROR(
                    render_clip(scene, character, deviation, name, prefix, frames, rendered));
                if (options_.all_clips) {
                    demo::LabelledRow row;
                    row.label = name;
                    const int shown = std::min<int>(kFramesPerClipRow, options_.frames);
                    for (int k = 0; k < shown; ++k)
                        row.frames.push_back(
                            frames[static_cast<std::size_t>(k * options_.frames / shown)]);
                    rows.push_back(std::move(row));
                }
                if (compared) passes.push_back(std::move(frames));
            }
        }
        if (options_.all_clips) {
            Result<demo::Image> sheet = demo::labelled_sheet(rows, std::min(options_.width, 128));
            if (!sheet) return sheet.status();
            const std::filesystem::path path = out_ / "contact-sheet.png";
            LATTICESKIN_RETURN_IF_ERROR(demo::write_png(path, *sheet));
            std::printf("contact sheet of every clip: %s\n", path.c_str());
        }
        if (compared) {
            // Frame k of every mode side by side, a row per frame, full size (the differences
            // are in the details).
            std::vector<demo::Image> tiles;
            for (int f = 0; f < options_.frames; ++f)
                for (const std::vector<demo::Image>& pass : passes)
                    tiles.push_back(pass[static_cast<std::size_t>(f)]);
            Result<demo::Image> sheet =
                demo::contact_sheet(tiles, static_cast<int>(passes.size()), options_.width);
            if (!sheet) return sheet.status();
            const std::filesystem::path path = out_ / "contact-sheet.png";
            LATTICESKIN_RETURN_IF_ERROR(demo::write_png(path, *sheet));
            std::string names;
            for (const character::RefinementLod::Mode mode : modes)
                names += std::string(names.empty() ? "" : ", ") + demo::to_string(mode);
            std::printf("contact sheet of every level of detail side by side (%s): %s\n",
                        names.c_str(), path.c_str());
        }
        return {};
    }

private:
    Status render_clip(demo::Scene& scene, demo::CharacterScene* character,
                       std::optional<LatticeDeviation>& deviation, const std::string& name,
                       const std::string& prefix, std::vector<demo::Image>& frames,
                       Rendered& rendered) {
        const int count = options_.frames;
        Result<lattice::AabbF> framing =
            demo::animation_bounds(scene, static_cast<std::uint32_t>(count));
        if (!framing) return framing.status();
        const float aspect = static_cast<float>(options_.width) / options_.height;
        const glm::vec2 viewport(static_cast<float>(options_.width),
                                 static_cast<float>(options_.height));
        const double step = scene.duration() / count;
        const double start = options_.start_time;
        const auto orbit_at = [&](int f) {
            demo::Orbit orbit;
            orbit.pitch = options_.elevation;
            if (options_.camera == CameraMotion::orbit)
                orbit.yaw += 6.2831853f * static_cast<float>(f) / static_cast<float>(count);
            return orbit;
        };
        // The pixels mode's pixels per unit come from the camera of the frame being updated.
        const auto look = [&](int f) -> Status {
            if (character == nullptr) return {};
            return character->set_view(demo::orbit_camera(*framing, orbit_at(f), aspect), viewport);
        };
        for (int k = 0; k < kSettleUpdates; ++k) {
            LATTICESKIN_RETURN_IF_ERROR(look(0));
            LATTICESKIN_RETURN_IF_ERROR(scene.update(start, 0.0));
        }
        std::vector<demo::SceneDraw> panels(1);
        panels[0].cage = options_.cage;
        panels[0].wireframe = options_.wireframe;
        if (options_.panels) {
            panels.assign(3, demo::SceneDraw{});
            panels[1].cage = true;
            panels[2].wireframe = true;
        }
        std::vector<demo::Image> panel_images(panels.size());
        const gl::GlFunctions& gl = gpu_.context.gl();
        double update_seconds = 0, render_seconds = 0, refinement_seconds = 0;
        std::uint32_t fewest = UINT32_MAX, most = 0;
        demo::SceneStats last;
        RefineWork work;
        reference::Deviation clip_deviation;
        Json changed = Json::array();
        std::uint64_t past = 0;
        cli::Progress progress(options_.all_clips ? "latticeskin-turntable: " + name + ": frames"
                                                  : "latticeskin-turntable: frames",
                               count);
        const auto started = std::chrono::steady_clock::now();
        for (int f = 0; f < count; ++f) {
            const demo::Orbit orbit = orbit_at(f);
            LATTICESKIN_RETURN_IF_ERROR(look(f));
            const auto update_start = std::chrono::steady_clock::now();
            LATTICESKIN_RETURN_IF_ERROR(scene.update(start + f * step, f == 0 ? 0.0 : step));
            update_seconds += seconds_since(update_start);
            for (std::size_t p = 0; p < panels.size(); ++p) {
                const auto render_start = std::chrono::steady_clock::now();
                gpu_.context.bind_framebuffer();
                LATTICESKIN_RETURN_IF_ERROR(gpu_.stage.draw(gpu_.renderer, scene, *framing, orbit,
                                                            aspect, panels[p], options_.backdrop));
                gl.Finish();
                render_seconds += seconds_since(render_start);
                panel_images[p] = gpu_.context.read_pixels();
            }
            last = scene.stats();
            refinement_seconds += last.refinement_seconds;
            fewest = std::min(fewest, last.triangles());
            most = std::max(most, last.triangles());
            if (character) {
                work.add(character->instance());
                Result<reference::Deviation> d = deviation->measure();
                if (!d) return d.status();
                clip_deviation.add(*d);
            }
            if (panels.size() == 1) {
                frames.push_back(std::move(panel_images[0]));
            } else {
                // Full-size tiles in one row.
                Result<demo::Image> row = demo::contact_sheet(
                    panel_images, static_cast<int>(panels.size()), options_.width);
                if (!row) return row.status();
                frames.push_back(std::move(row).value());
            }
            const std::string file = frame_name(prefix, f);
            LATTICESKIN_RETURN_IF_ERROR(demo::write_png(out_ / file, frames.back()));
            if (options_.compare) {
                Result<std::uint64_t> n = compare(file, frames.back());
                if (!n) return n.status();
                changed.push_back(*n);
                past += *n > options_.max_changed_pixels;
            }
            progress.update(f + 1);
        }
        const double total_seconds = seconds_since(started);
        const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
        Result<demo::Image> sheet = demo::contact_sheet(
            frames, columns, std::min(options_.width, 256) * static_cast<int>(panels.size()));
        if (!sheet) return sheet.status();
        const std::string sheet_name = prefix + "contact-sheet.png";
        LATTICESKIN_RETURN_IF_ERROR(demo::write_png(out_ / sheet_name, *sheet));

        std::string animated;
        if (options_.animated_webp) {
            // Real time: the loop's duration over the frames (a still model: 10 per second).
            const double duration = scene.duration() > 0.0 ? scene.duration() : 0.1 * count;
            const int frame_ms = std::max(1, static_cast<int>(std::lround(duration * 1e3 / count)));
            animated = prefix + "animation.webp";
            LATTICESKIN_RETURN_IF_ERROR(
                demo::write_animated_webp(out_ / animated, frames, frame_ms));
        }

        const char* mode =
            character ? demo::to_string(character->refinement_mode()) : "Table 1's settings";
        std::printf("animation: %s (%.2f s, one loop over %d frames from %.3g s); refinement: %s\n",
                    name.c_str(), scene.duration(), count, start, mode);
        std::printf(
            "last frame: %u vertices, %u triangles: %u FFD, %u blend, %u LBS, %u rigid "
            "(%u draw calls); at most %u triangles in a frame\n",
            last.vertices, last.triangles(), last.lattice_triangles, last.blend_triangles,
            last.direct_triangles, last.rigid_triangles, last.draw_calls, most);
        std::printf("frames: %s ... %s (%d)\n", (out_ / frame_name(prefix, 0)).c_str(),
                    (out_ / frame_name(prefix, count - 1)).c_str(), count);
        std::printf("contact sheet: %s\n", (out_ / sheet_name).c_str());
        if (!animated.empty()) std::printf("animated: %s\n", (out_ / animated).c_str());
        const double frame_seconds = update_seconds + render_seconds;
        const double refinement_share =
            frame_seconds > 0.0 ? refinement_seconds / frame_seconds : 0.0;
        std::printf(
            "average frame time: %.1f ms (%.1f ms animation, controllers, refinement and upload; "
            "%.1f ms to render %dx%d), %.1f ms with readback, PNG writing and measurements; "
            "refinement %.3f ms, %.1f%% of the frame\n",
            frame_seconds * 1e3 / count, update_seconds * 1e3 / count, render_seconds * 1e3 / count,
            options_.width, options_.height, total_seconds * 1e3 / count,
            refinement_seconds * 1e3 / count, 100.0 * refinement_share);
        if (options_.compare) {
            std::printf(
                "compare: %llu of %d frames differ from %s by more than %llu pixels "
                "(tolerance %d)\n",
                static_cast<unsigned long long>(past), count, options_.compare->c_str(),
                static_cast<unsigned long long>(options_.max_changed_pixels), options_.tolerance);
        }

        Json clip;
        clip["name"] = name;
        clip["index"] = scene.animation();
        clip["duration_s"] = scene.duration();
        clip["frames"] = count;
        clip["first_frame"] = frame_name(prefix, 0);
        clip["contact_sheet"] = sheet_name;
        if (!animated.empty()) clip["animated"] = animated;
        clip["triangles"] = triangle_range(fewest, most);
        clip["refine"] = character ? Json(mode) : Json(nullptr);
        clip["start_time_s"] = start;
        clip["refinement"] = work.json();
        clip["frame_ms"] = frame_seconds * 1e3 / count;
        clip["update_ms"] = update_seconds * 1e3 / count;
        clip["render_ms"] = render_seconds * 1e3 / count;
        // Of update_ms: the refinement stage alone, and its share of the whole frame.
        clip["refinement_ms"] = refinement_seconds * 1e3 / count;
        clip["refinement_share"] = refinement_share;
        clip["deviation_rms"] = character ? Json(clip_deviation.rms()) : Json(nullptr);
        clip["deviation_max"] = character ? Json(clip_deviation.max) : Json(nullptr);
        if (options_.compare) {
            clip["changed_pixels"] = std::move(changed);
            clip["frames_past_max_changed_pixels"] = past;
        }
        rendered.clips.push_back(std::move(clip));
        rendered.frames += count;
        rendered.fewest = std::min(rendered.fewest, fewest);
        rendered.most = std::max(rendered.most, most);
        rendered.deviation.add(clip_deviation);
        rendered.past_tolerance += past;
        return {};
    }

    // Changed pixels of a frame against the file of the same name under --compare.
    Result<std::uint64_t> compare(const std::string& file, const demo::Image& frame) {
        const std::filesystem::path earlier = *options_.compare / file;
        Result<demo::Image> image = demo::read_png(earlier);
        if (!image) return image.status();
        Result<std::size_t> n = demo::changed_pixels(frame, *image, options_.tolerance);
        if (!n) return Status(n.status()).with_context(earlier.string() + ": ");
        return static_cast<std::uint64_t>(*n);
    }

    const std::filesystem::path& out_;
    const RenderOptions& options_;
    Gpu& gpu_;
};

}  // namespace

ModelOutcome render_model(const std::optional<std::filesystem::path>& model,
                          const std::filesystem::path& out, const RenderOptions& options,
                          Gpu& gpu) {
    ModelOutcome outcome;
    const Result<std::string> removed = prepare_output_folder(out);
    if (!removed) {
        outcome.failed = true;
        outcome.error = removed.status().message();
        return outcome;
    }
    if (!removed->empty()) std::printf("output: %s\n", removed->c_str());

    WarningLog warnings;
    demo::SceneOptions scene_options = options.scene;
    scene_options.model = model;
    scene_options.log = LogSink{WarningLog::print, &warnings};
    Json report;
    report["model"] =
        model ? model->string()
              : std::string(options.scene.builtin == procedural::BuiltinModel::bending_tube
                                ? "(the built-in bending tube)"
                                : "(the built-in default asset)");
    report["failed"] = false;
    const auto setup_start = std::chrono::steady_clock::now();
    Rendered rendered;
    Status status;
    {
        // Destroyed before the next model's (its GL objects with the context current).
        Result<std::unique_ptr<demo::Scene>> created =
            demo::create_scene(gpu.renderer, scene_options);
        if (created) {
            demo::Scene& scene = **created;
            const double setup_seconds = seconds_since(setup_start);
            std::printf("scene: %s\n", scene.description().c_str());
            report["scene"] = scene.description();
            report["setup_ms"] = setup_seconds * 1e3;
            status = ModelRun(out, options, gpu).run(scene, rendered);
            std::printf("GL: %s\n", gpu.context.description().c_str());
            std::printf(
                "FFD path: %s (%s)\n", gl::to_string(gpu.renderer.ffd_path()),
                gpu.forced_path ? "--ffd-path" : "the fastest path matching the uniform reference");
            std::printf("set-up: %.0f ms (import or build, character set-up, GPU buffers)\n",
                        setup_seconds * 1e3);
        } else {
            status = created.status();
        }
    }
    report["size"] = {options.width, options.height};
    report["refine_pixels"] = options.refine_pixels;
    report["frames"] = rendered.frames;
    report["triangles"] =
        rendered.frames > 0 ? triangle_range(rendered.fewest, rendered.most) : Json(nullptr);
    report["lattice_vertex_fraction"] =
        rendered.measured ? Json(rendered.lattice_fraction) : Json(nullptr);
    report["deviation_rms"] =
        rendered.measured && rendered.frames > 0 ? Json(rendered.deviation.rms()) : Json(nullptr);
    report["deviation_max"] =
        rendered.measured && rendered.frames > 0 ? Json(rendered.deviation.max) : Json(nullptr);
    report["clips"] = std::move(rendered.clips);
    report["warnings"] = warnings.messages;
    if (!status) {
        outcome.failed = true;
        outcome.error = status.message();
        report["failed"] = true;
        report["error"] = outcome.error;
    }
    if (options.compare) {
        report["compare"] = {{"reference", options.compare->string()},
                             {"tolerance", options.tolerance},
                             {"max_changed_pixels", options.max_changed_pixels},
                             {"frames_past_max_changed_pixels", rendered.past_tolerance}};
    }
    outcome.past_tolerance = rendered.past_tolerance;
    const std::filesystem::path report_path = out / "report.json";
    if (Status written = write_report(report_path, report); !written && !outcome.failed) {
        outcome.failed = true;
        outcome.error = written.message();
    }
    std::printf("report: %s\n", report_path.c_str());
    return outcome;
}

}  // namespace latticeskin::turntable
