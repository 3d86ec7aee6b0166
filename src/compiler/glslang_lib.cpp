// glslang as a library, behind a small C ABI for shadelab's glslang worker
// process (src/compiler/glslang_worker.rs). Only that worker calls it: glslang
// has crashed on legal input, so it never runs inside the process that reports
// to the user.
//
// Each job does what glslangValidator 12 does for shadelab's two command lines,
// through the same C++ API its StandAlone.cpp uses, and prints the same text:
//   vulkan = 0, the check of the student's original text:
//     `glslangValidator -d FILE` for one stage (the handle API, ShCompile), or
//     `glslangValidator -d -l VS FS` for two (TShader + TProgram, linked);
//     default version 110 (`-d`: a file without #version is desktop GLSL 1.10,
//     as GL reads it, not glslang's own default of GLSL ES 1.00), no forced
//     profile, EShMsgDefault.
//   vulkan = 1, the compile of the adapted text: `glslangValidator -V VS [FS]`:
//     Vulkan 1.0 client, SPIR-V 1.0 target, input semantics 100,
//     EShMsgSpvRules | EShMsgVulkanRules, linked, IO mapped, then GlslangToSpv
//     with the validator's default options (no optimisation, no debug info).
// A third job validates SPIR-V as `spirv-val --target-env vulkan1.0 -` does,
// through SPIRV-Tools (linked in for glslang's SPIR-V back end anyway), and
// prints what spirv-val prints (its CLI message consumer's format).
//
// The process-wide set-up (InitializeProcess) happens once, so glslang's
// built-in symbol tables, the expensive part of every glslangValidator run, are
// built once per worker and reused by every later job.

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <spirv-tools/libspirv.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <list>
#include <new>
#include <string>
#include <vector>

namespace {

// glslangValidator's exit codes (StandAlone.cpp, TFailCode).
const int kSuccess = 0;
const int kFailCompile = 2;
const int kFailLink = 3;

// The messages glslangValidator would print on stdout, in its order.
struct Output {
    int exit_code = kSuccess;
    std::string log;
    std::vector<unsigned int> spirv[2];
};

// StandAlone.cpp's PutsIfNonEmpty: puts() adds the newline.
void puts_if_non_empty(std::string& log, const char* text) {
    if (text != nullptr && text[0] != '\0') {
        log += text;
        log += '\n';
    }
}

// The version of a file without #version: desktop GLSL 1.10 (glslangValidator -d).
const int kDesktopDefaultVersion = 110;

EShLanguage language(int stage) { return stage == 0 ? EShLangVertex : EShLangFragment; }

// One stage without -l: glslangValidator compiles it with the handle API and
// prints the info log, preceded by the file name when the log is not empty.
void compile_alone(Output& out, int stage, const char* name, const char* text) {
    ShHandle compiler = ShConstructCompiler(language(stage), 0);
    if (compiler == nullptr) {
        out.exit_code = kFailCompile;
        return;
    }
    const char* strings[1] = {text};
    int ok = ShCompile(compiler, strings, 1, nullptr, EShOptNone, GetDefaultResources(), 0,
                       kDesktopDefaultVersion, false, EShMsgDefault);
    const char* info = ShGetInfoLog(compiler);
    if (info != nullptr && info[0] != '\0') {
        puts_if_non_empty(out.log, name);
        puts_if_non_empty(out.log, info);
    }
    ShDestruct(compiler);
    if (ok == 0)
        out.exit_code = kFailCompile;
}

// -l and -V: every stage parsed into one program, linked, reported; for -V
// also IO-mapped and translated to SPIR-V (StandAlone.cpp,
// CompileAndLinkShaderUnits).
void compile_and_link(Output& out, bool vulkan, int count, const int* stages,
                      const char* const* names, const char* const* texts) {
    EShMessages messages = EShMsgDefault;
    if (vulkan)
        messages = (EShMessages)(messages | EShMsgSpvRules | EShMsgVulkanRules);
    bool compile_failed = false;
    bool link_failed = false;

    std::list<glslang::TShader*> shaders;
    glslang::TProgram* program = new glslang::TProgram;
    for (int i = 0; i < count; ++i) {
        EShLanguage lang = language(stages[i]);
        glslang::TShader* shader = new glslang::TShader(lang);
        const char* strings[1] = {texts[i]};
        const char* file_names[1] = {names[i]};
        shader->setStringsWithLengthsAndNames(strings, nullptr, file_names, 1);
        if (vulkan) {
            shader->setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
            shader->setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
            shader->setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
        }
        shaders.push_back(shader);
        // glslangValidator passes a directory-stack includer; a shader that
        // includes a file fails the same way with the default (forbidding) one,
        // since shadelab's scratch folders hold no headers.
        int default_version = vulkan ? 100 : kDesktopDefaultVersion;
        if (!shader->parse(GetDefaultResources(), default_version, false, messages))
            compile_failed = true;
        program->addShader(shader);
        puts_if_non_empty(out.log, names[i]);
        puts_if_non_empty(out.log, shader->getInfoLog());
        puts_if_non_empty(out.log, shader->getInfoDebugLog());
    }

    if (!program->link(messages))
        link_failed = true;
    if (vulkan && !program->mapIO())
        link_failed = true;
    puts_if_non_empty(out.log, program->getInfoLog());
    puts_if_non_empty(out.log, program->getInfoDebugLog());

    if (vulkan) {
        if (compile_failed || link_failed) {
            out.log += "SPIR-V is not generated for failed compile or link\n";
        } else {
            // Stage by stage in glslang's order, as glslangValidator does.
            for (int stage = 0; stage < 2; ++stage) {
                glslang::TIntermediate* intermediate = program->getIntermediate(language(stage));
                if (intermediate == nullptr)
                    continue;
                spv::SpvBuildLogger logger;
                glslang::SpvOptions options;
                // glslangValidator sets disableOptimizer from -Od, so it is
                // false here; with optimizeSize off GLSL input is not optimised.
                options.disableOptimizer = false;
                glslang::GlslangToSpv(*intermediate, out.spirv[stage], &logger, &options);
                out.log += logger.getAllMessages();
            }
        }
    }

    // The program goes before the shaders: it may hold what it merged from them
    // (the order StandAlone.cpp frees them in).
    delete program;
    while (!shaders.empty()) {
        delete shaders.back();
        shaders.pop_back();
    }
    if (compile_failed)
        out.exit_code = kFailCompile;
    else if (link_failed)
        out.exit_code = kFailLink;
}

}  // namespace

extern "C" {

struct shadelab_glslang_output;

// Takes the process's stdout out of glslang's reach: returns a new descriptor
// for the original stdout (the worker writes its replies there) and points
// descriptor 1 at stderr, so nothing glslang or SPIRV-Tools print (their
// libraries do have a few printf and std::cout calls) can be mistaken for a
// reply. Returns -1 on failure.
int shadelab_glslang_private_stdout(void) {
    fflush(stdout);
    int replies = dup(1);
    if (replies < 0)
        return -1;
    if (dup2(2, 1) < 0) {
        close(replies);
        return -1;
    }
    return replies;
}

// Once per process, before the first job. Returns 0 on failure.
int shadelab_glslang_init(void) {
    try {
        return glslang::InitializeProcess() ? 1 : 0;
    } catch (...) {
        return 0;
    }
}

// Runs one job; `stages[i]` is 0 (vertex) or 1 (fragment), `names[i]` the file
// name glslang prints, `texts[i]` the NUL-terminated source. Returns null when
// glslang threw or memory ran out (the caller reports the job as failed).
shadelab_glslang_output* shadelab_glslang_run(int vulkan, int count, const int* stages,
                                              const char* const* names,
                                              const char* const* texts) {
    try {
        Output* out = new Output;
        if (!vulkan && count == 1)
            compile_alone(*out, stages[0], names[0], texts[0]);
        else
            compile_and_link(*out, vulkan != 0, count, stages, names, texts);
        return reinterpret_cast<shadelab_glslang_output*>(out);
    } catch (...) {
        return nullptr;
    }
}

// Validates `count` words for Vulkan 1.0 with spirv-val's default options.
// The log is what spirv-val prints: warnings and notes on stdout, errors on
// stderr, here stdout's text first, as a terminal capture joins them.
shadelab_glslang_output* shadelab_spirv_validate(const uint32_t* words, size_t count) {
    try {
        Output* out = new Output;
        std::string to_stdout;
        std::string to_stderr;
        {
            spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_0);
            tools.SetMessageConsumer([&](spv_message_level_t level, const char*,
                                         const spv_position_t& position, const char* message) {
                std::string line = ": line " + std::to_string(position.index) + ": " + message + "\n";
                switch (level) {
                case SPV_MSG_FATAL:
                case SPV_MSG_INTERNAL_ERROR:
                case SPV_MSG_ERROR:
                    to_stderr += "error" + line;
                    break;
                case SPV_MSG_WARNING:
                    to_stdout += "warning" + line;
                    break;
                case SPV_MSG_INFO:
                    to_stdout += "info" + line;
                    break;
                default:
                    break;
                }
            });
            spvtools::ValidatorOptions options;
            out->exit_code = tools.Validate(words, count, options) ? 0 : 1;
        }
        out->log = to_stdout + to_stderr;
        return reinterpret_cast<shadelab_glslang_output*>(out);
    } catch (...) {
        return nullptr;
    }
}

int shadelab_glslang_exit_code(const shadelab_glslang_output* out) {
    return reinterpret_cast<const Output*>(out)->exit_code;
}

const char* shadelab_glslang_log(const shadelab_glslang_output* out, size_t* len) {
    const Output* o = reinterpret_cast<const Output*>(out);
    *len = o->log.size();
    return o->log.data();
}

// The SPIR-V words of `stage` (0 vertex, 1 fragment); `*words` is 0 when none.
const uint32_t* shadelab_glslang_spirv(const shadelab_glslang_output* out, int stage,
                                       size_t* words) {
    const std::vector<unsigned int>& spirv =
        reinterpret_cast<const Output*>(out)->spirv[stage == 0 ? 0 : 1];
    *words = spirv.size();
    return reinterpret_cast<const uint32_t*>(spirv.data());
}

void shadelab_glslang_free(shadelab_glslang_output* out) {
    delete reinterpret_cast<Output*>(out);
}

}  // extern "C"
