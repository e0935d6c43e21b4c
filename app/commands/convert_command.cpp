// `mist convert IN.(test|json) [-o OUT.json]`: writes the scene in mist's JSON format, with the
// settings the input file implies (defaults included) as its "settings" object, so the result
// renders the same image as the input. Without -o the document goes to standard output.
#include <cstdio>
#include <fstream>

#include "app/commands/commands.h"
#include "app/commands/scene_input.h"
#include "formats/scene_json.h"

namespace mist::cli {
namespace {

struct ConvertOptions {
    SceneInput input;
    std::string output;
    bool compact = false;
};

int run_convert(const ConvertOptions& opt) {
    const ResolvedInput in = resolve_input(opt.input);
    const std::string text =
        scene_to_json(in.loaded.scene, &in.settings).dump(opt.compact ? -1 : 1) + "\n";
    if (opt.output.empty()) {
        std::fwrite(text.data(), 1, text.size(), stdout);
        return kOk;
    }
    if (std::filesystem::path(opt.output).extension() != ".json")
        throw InputError("-o " + opt.output, "convert writes mist JSON scenes (.json)");
    std::ofstream f(opt.output, std::ios::binary);
    f << text;
    if (!f) throw std::runtime_error(opt.output + ": cannot write file");
    return kOk;
}

}  // namespace

void add_convert_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<ConvertOptions>();
    CLI::App* cmd =
        app.add_subcommand("convert", "Convert a scene (.test or .json) to mist's JSON format");
    cmd->add_option("scene", opt->input.scene, "Input scene file")->required();
    cmd->add_option("-o,--output", opt->output, "Output .json file (default: standard output)");
    cmd->add_option("--settings", opt->input.settings_file, "JSON settings file to fold in");
    cmd->add_option("--set", opt->input.assignments, "Fold in a setting: key=value (repeatable)");
    cmd->add_flag("--compact", opt->compact, "One line instead of indented JSON");
    cmd->callback(
        [opt, &exit_code] { exit_code = run_guarded([&] { return run_convert(*opt); }); });
}

}  // namespace mist::cli
