/*
 * min_runner: the minimal C Vulkan runner that the runner's benchmark targets
 * are measured against (tools/bench-render builds and runs it beside shadelab).
 *
 * It draws one precompiled SPIR-V pair (the Phong_b.vert.spv / Phong_b.frag.spv
 * that `shadelab build glsl/vsPhong_b.txt --out DIR` writes) on an OBJ model into
 * an RGBA32F colour target with a D32 depth buffer, copies the target into a
 * host-visible buffer, and writes it as an 8-bit RGB PNG through libpng (stored
 * deflate blocks, see write_png), with the values clamped to [0, 1] and no sRGB
 * encoding: the same formats, draw, readback and file I/O as
 * `shadelab render phong_b bunny.obj -o x.png`, without the GLSL compile,
 * reflection, checks and reporting. No validation layers, as shadelab render
 * runs by default (MIN_RUNNER_VALIDATION=1 turns them on, see on_message). No VkPipelineCache: lavapipe's holds only its 32-byte header;
 * Mesa's own disk cache (XDG_CACHE_HOME/mesa_shader_cache) serves both programs.
 *
 * What it hard-codes, taken from Phong_b.interface.json and shadelab's defaults:
 *   vertex locations 0 position, 1 normal, 2 color (vec3 each, 36-byte stride);
 *   set 0 binding 0: a 272-byte std140 block, ModelViewProjection at 0, ModelView
 *   64, View 128, NormalMatrix (mat3, three vec4 columns) 192, light_position 240,
 *   ka 252, kd 256, ks 260, shininess 264;
 *   the orbit camera (azimuth 0, elevation 20 degrees, distance 3, fov 45, near
 *   1.5, far 4.5), the light at (3, 4, 5), the model centred on its bounding box
 *   and scaled to the unit sphere, colour 0.8 grey, area-weighted smooth normals
 *   (the OBJ reader takes `v` and `f` lines only, as bunny.obj has no normals).
 *
 * Build: cc -O2 -o min_runner min_runner.c -lvulkan -lpng -lm
 *        (Debian: libvulkan-dev, libpng-dev; tools/setup installs them)
 * Usage: min_runner VERT.spv FRAG.spv MODEL.obj OUT.png [SIZE]   (SIZE: 512)
 */
#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <vulkan/vulkan.h>

static void die(const char *what, const char *detail) {
    fprintf(stderr, "min_runner: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    exit(1);
}

#define VK(call)                                                                \
    do {                                                                        \
        VkResult r_ = (call);                                                   \
        if (r_ != VK_SUCCESS) {                                                 \
            fprintf(stderr, "min_runner: %s failed: VkResult %d\n", #call, r_); \
            exit(1);                                                            \
        }                                                                       \
    } while (0)

static void *read_file(const char *path, size_t *size) {
    FILE *f = fopen(path, "rb");
    if (!f) die("cannot open", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    if (n <= 0) die("empty file", path);
    void *data = malloc((size_t)n + 1);
    if (fread(data, 1, (size_t)n, f) != (size_t)n) die("cannot read", path);
    fclose(f);
    ((char *)data)[n] = 0;
    *size = (size_t)n;
    return data;
}

/* ---- the model ---------------------------------------------------------- */

typedef struct {
    float position[3], normal[3], color[3];
} Vertex;

typedef struct {
    Vertex *vertices;
    uint32_t vertex_count;
    uint32_t *indices;
    uint32_t index_count;
} Mesh;

/* `v x y z` and `f a b c ...` (polygons as fans; `a/t/n` takes a; negative
 * indices count back), nothing else. */
static Mesh load_obj(const char *path) {
    size_t size;
    char *text = read_file(path, &size);
    uint32_t vcap = 1024, icap = 4096;
    Mesh m = {malloc(vcap * sizeof(Vertex)), 0, malloc(icap * sizeof(uint32_t)), 0};
    int line_no = 0;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        line_no++;
        if (line[0] == 'v' && line[1] == ' ') {
            if (m.vertex_count == vcap) m.vertices = realloc(m.vertices, (vcap *= 2) * sizeof(Vertex));
            Vertex *v = &m.vertices[m.vertex_count++];
            memset(v, 0, sizeof *v);
            if (sscanf(line + 2, "%f %f %f", &v->position[0], &v->position[1], &v->position[2]) != 3)
                die("malformed vertex line in", path);
            v->color[0] = v->color[1] = v->color[2] = 0.8f;
        } else if (line[0] == 'f' && line[1] == ' ') {
            long corner[64];
            int n = 0;
            for (char *p = line + 2; *p && n < 64;) {
                char *end;
                long i = strtol(p, &end, 10);
                if (end == p) break;
                corner[n++] = i < 0 ? (long)m.vertex_count + i : i - 1;
                p = end;
                while (*p && *p != ' ' && *p != '\t') p++;
            }
            for (int k = 0; k < n; k++)
                if (corner[k] < 0 || corner[k] >= (long)m.vertex_count) die("face index out of range in", path);
            for (int k = 2; k < n; k++) {
                if (m.index_count + 3 > icap) m.indices = realloc(m.indices, (icap *= 2) * sizeof(uint32_t));
                m.indices[m.index_count++] = (uint32_t)corner[0];
                m.indices[m.index_count++] = (uint32_t)corner[k - 1];
                m.indices[m.index_count++] = (uint32_t)corner[k];
            }
        }
    }
    free(text);
    if (m.index_count == 0) die("no faces in", path);
    /* Area-weighted smooth normals: the cross product's length is twice the area. */
    double *sum = calloc(m.vertex_count * 3, sizeof(double));
    for (uint32_t t = 0; t < m.index_count; t += 3) {
        const float *a = m.vertices[m.indices[t]].position;
        const float *b = m.vertices[m.indices[t + 1]].position;
        const float *c = m.vertices[m.indices[t + 2]].position;
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) sum[m.indices[t + k] * 3 + j] += n[j];
    }
    for (uint32_t i = 0; i < m.vertex_count; i++) {
        double *s = &sum[i * 3];
        double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        for (int j = 0; j < 3; j++) m.vertices[i].normal[j] = len > 0 ? (float)(s[j] / len) : (j == 1);
    }
    free(sum);
    return m;
}

/* ---- matrices: column-major doubles, OpenGL conventions ----------------- */

static void mul(const double *a, const double *b, double *out) {
    double r[16];
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            double s = 0;
            for (int k = 0; k < 4; k++) s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    memcpy(out, r, sizeof r);
}

/* Centre the bounding box on the origin and scale the farthest vertex to 1. */
static void model_matrix(const Mesh *m, double *out) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < m->vertex_count; i++)
        for (int j = 0; j < 3; j++) {
            double p = m->vertices[i].position[j];
            lo[j] = p < lo[j] ? p : lo[j];
            hi[j] = p > hi[j] ? p : hi[j];
        }
    double c[3], radius = 0;
    for (int j = 0; j < 3; j++) c[j] = (lo[j] + hi[j]) * 0.5;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double s = 0;
        for (int j = 0; j < 3; j++) s += pow(m->vertices[i].position[j] - c[j], 2);
        radius = fmax(radius, sqrt(s));
    }
    double k = radius > 0 ? 1 / radius : 1;
    double r[16] = {k, 0, 0, 0, 0, k, 0, 0, 0, 0, k, 0, -c[0] * k, -c[1] * k, -c[2] * k, 1};
    memcpy(out, r, sizeof r);
}

static void look_at(const double *eye, double *out) {
    double f[3] = {-eye[0], -eye[1], -eye[2]}, up[3] = {0, 1, 0};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int j = 0; j < 3; j++) f[j] /= fl;
    double s[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
    double sl = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int j = 0; j < 3; j++) s[j] /= sl;
    double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
    double r[16] = {s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
                    -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]),
                    -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]),
                    f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2], 1};
    memcpy(out, r, sizeof r);
}

/* glFrustum-style perspective with depth in [-w, w]. */
static void perspective(double fov_y, double aspect, double near, double far, double *out) {
    double t = 1 / tan(fov_y / 2);
    double r[16] = {t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1,
                    0, 0, 2 * far * near / (near - far), 0};
    memcpy(out, r, sizeof r);
}

/* The std140 block of Phong_b. Without VK_EXT_depth_clip_control the projection
 * maps OpenGL's depth to Vulkan's [0, w]. */
static void fill_uniforms(const Mesh *mesh, uint32_t width, uint32_t height, int clip_control, float *block) {
    const double pi = 3.14159265358979323846;
    double el = 20 * pi / 180, dist = 3;
    double eye[3] = {0, sin(el) * dist, cos(el) * dist};
    double model[16], view[16], proj[16], mv[16], mvp[16];
    model_matrix(mesh, model);
    look_at(eye, view);
    perspective(45 * pi / 180, (double)width / height, dist - 1.5, dist + 1.5, proj);
    if (!clip_control) {
        double fix[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0.5, 0, 0, 0, 0.5, 1};
        mul(fix, proj, proj);
    }
    mul(view, model, mv);
    mul(proj, mv, mvp);
    memset(block, 0, 272);
    for (int i = 0; i < 16; i++) {
        block[i] = (float)mvp[i];
        block[16 + i] = (float)mv[i];
        block[32 + i] = (float)view[i];
    }
    /* NormalMatrix: the inverse transpose of ModelView's 3x3 = cofactors / det. */
    double a[3][3];
    for (int c = 0; c < 3; c++)
        for (int r = 0; r < 3; r++) a[c][r] = mv[c * 4 + r];
    double det = a[0][0] * (a[1][1] * a[2][2] - a[2][1] * a[1][2]) - a[1][0] * (a[0][1] * a[2][2] - a[2][1] * a[0][2]) +
                 a[2][0] * (a[0][1] * a[1][2] - a[1][1] * a[0][2]);
    for (int c = 0; c < 3; c++)
        for (int r = 0; r < 3; r++) {
            int c1 = (c + 1) % 3, c2 = (c + 2) % 3, r1 = (r + 1) % 3, r2 = (r + 2) % 3;
            block[48 + c * 4 + r] = (float)((a[c1][r1] * a[c2][r2] - a[c1][r2] * a[c2][r1]) / det);
        }
    block[60] = 3, block[61] = 4, block[62] = 5; /* light_position, world space */
    block[63] = 0.1f;                             /* ka */
    block[64] = 0.8f;                             /* kd */
    block[65] = 0.5f;                             /* ks */
    block[66] = 32.0f;                            /* shininess */
}

/* ---- Vulkan ------------------------------------------------------------- */

static VkDevice dev;
static VkPhysicalDeviceMemoryProperties mem_props;

static VkDeviceMemory allocate(VkMemoryRequirements req, VkMemoryPropertyFlags want) {
    for (uint32_t i = 0; i < mem_props.memoryTypeCount; i++) {
        if ((req.memoryTypeBits & (1u << i)) && (mem_props.memoryTypes[i].propertyFlags & want) == want) {
            VkMemoryAllocateInfo info = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, NULL, req.size, i};
            VkDeviceMemory mem;
            VK(vkAllocateMemory(dev, &info, NULL, &mem));
            return mem;
        }
    }
    die("no memory type", NULL);
    return VK_NULL_HANDLE;
}

typedef struct {
    VkBuffer buffer;
    VkDeviceMemory memory;
    void *mapped;
} Buffer;

static Buffer make_buffer(VkDeviceSize size, VkBufferUsageFlags usage, const void *data) {
    Buffer b;
    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    VK(vkCreateBuffer(dev, &info, NULL, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev, b.buffer, &req);
    b.memory = allocate(req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VK(vkBindBufferMemory(dev, b.buffer, b.memory, 0));
    VK(vkMapMemory(dev, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
    if (data) memcpy(b.mapped, data, size);
    return b;
}

static void destroy_buffer(Buffer *b) {
    vkDestroyBuffer(dev, b->buffer, NULL);
    vkFreeMemory(dev, b->memory, NULL);
}

typedef struct {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
} Image;

static Image make_image(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    Image im;
    VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = (VkExtent3D){w, h, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    VK(vkCreateImage(dev, &info, NULL, &im.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, im.image, &req);
    im.memory = allocate(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK(vkBindImageMemory(dev, im.image, im.memory, 0));
    VkImageViewCreateInfo vinfo = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vinfo.image = im.image;
    vinfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vinfo.format = format;
    vinfo.subresourceRange = (VkImageSubresourceRange){aspect, 0, 1, 0, 1};
    VK(vkCreateImageView(dev, &vinfo, NULL, &im.view));
    return im;
}

static void destroy_image(Image *im) {
    vkDestroyImageView(dev, im->view, NULL);
    vkDestroyImage(dev, im->image, NULL);
    vkFreeMemory(dev, im->memory, NULL);
}

static void barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                    VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stage,
                    VkAccessFlags2 dst_access) {
    VkImageMemoryBarrier2 b = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = (VkImageSubresourceRange){aspect, 0, 1, 0, 1};
    VkDependencyInfo dep = {VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

static VkShaderModule load_shader(const char *path) {
    size_t size;
    uint32_t *code = read_file(path, &size);
    if (size % 4 || code[0] != 0x07230203) die("not a SPIR-V module", path);
    VkShaderModuleCreateInfo info = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = size;
    info.pCode = code;
    VkShaderModule module;
    VK(vkCreateShaderModule(dev, &info, NULL, &module));
    free(code);
    return module;
}

static unsigned char to_u8(float x) {
    if (isnan(x)) return 0;
    x = x < 0 ? 0 : x > 1 ? 1 : x;
    return (unsigned char)lrintf(x * 255.0f);
}

static void write_png(const char *path, const float *rgba, uint32_t w, uint32_t h) {
    unsigned char *rgb = malloc((size_t)w * h * 3);
    for (size_t i = 0; i < (size_t)w * h; i++)
        for (int c = 0; c < 3; c++) rgb[i * 3 + c] = to_u8(rgba[i * 4 + c]);
    FILE *f = fopen(path, "wb");
    if (!f) die("cannot write", path);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (!png || !info || setjmp(png_jmpbuf(png))) die("libpng failed writing", path);
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    /* Stored (uncompressed) deflate blocks and no filtering: libpng's fast settings
     * (level 1, adaptive filters) take about 16 ms here against about 2 ms for
     * shadelab's encoder (fdeflate), which would flatter shadelab; stored blocks
     * take about as long as shadelab's write. */
    png_set_compression_level(png, 0);
    png_set_filter(png, 0, PNG_FILTER_NONE);
    png_write_info(png, info);
    for (uint32_t y = 0; y < h; y++) png_write_row(png, rgb + (size_t)y * w * 3);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    fclose(f);
    free(rgb);
}

/* With MIN_RUNNER_VALIDATION=1: every warning and error of the validation layer
 * is printed and makes the exit status 1 (tools/bench-render checks this once). */
static int validation_messages;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT type,
                                                 const VkDebugUtilsMessengerCallbackDataEXT *data, void *user) {
    (void)type, (void)user;
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        fprintf(stderr, "min_runner: validation: %s\n", data->pMessage);
        validation_messages++;
    }
    return VK_FALSE;
}

int main(int argc, char **argv) {
    if (argc < 5 || argc > 6) {
        fprintf(stderr, "usage: min_runner VERT.spv FRAG.spv MODEL.obj OUT.png [SIZE]\n");
        return 2;
    }
    uint32_t width = argc == 6 ? (uint32_t)atoi(argv[5]) : 512, height = width;
    if (width == 0 || width > 16384) die("SIZE must be 1 to 16384", argv[5]);
    Mesh mesh = load_obj(argv[3]);

    VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "min_runner";
    app.apiVersion = VK_API_VERSION_1_3;
    const char *validation = getenv("MIN_RUNNER_VALIDATION");
    int validate = validation && !strcmp(validation, "1");
    const char *layer = "VK_LAYER_KHRONOS_validation", *debug_ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_message;
    VkInstanceCreateInfo iinfo = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    iinfo.pApplicationInfo = &app;
    if (validate) {
        iinfo.pNext = &messenger_info;
        iinfo.enabledLayerCount = 1;
        iinfo.ppEnabledLayerNames = &layer;
        iinfo.enabledExtensionCount = 1;
        iinfo.ppEnabledExtensionNames = &debug_ext;
    }
    VkInstance instance;
    VK(vkCreateInstance(&iinfo, NULL, &instance));
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    if (validate) {
        PFN_vkCreateDebugUtilsMessengerEXT create =
            (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT");
        VK(create(instance, &messenger_info, NULL, &messenger));
    }

    uint32_t count = 0;
    VK(vkEnumeratePhysicalDevices(instance, &count, NULL));
    if (count == 0) die("no Vulkan device", NULL);
    VkPhysicalDevice *pds = malloc(count * sizeof *pds);
    VK(vkEnumeratePhysicalDevices(instance, &count, pds));
    VkPhysicalDevice pd = pds[0];
    free(pds);
    vkGetPhysicalDeviceMemoryProperties(pd, &mem_props);
    uint32_t nfam = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nfam, NULL);
    VkQueueFamilyProperties *fams = malloc(nfam * sizeof *fams);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nfam, fams);
    uint32_t family = UINT32_MAX;
    for (uint32_t i = 0; i < nfam && family == UINT32_MAX; i++)
        if (fams[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) family = i;
    free(fams);
    if (family == UINT32_MAX) die("no graphics queue", NULL);

    uint32_t next = 0;
    VK(vkEnumerateDeviceExtensionProperties(pd, NULL, &next, NULL));
    VkExtensionProperties *exts = malloc(next * sizeof *exts);
    VK(vkEnumerateDeviceExtensionProperties(pd, NULL, &next, exts));
    int clip_control = 0;
    for (uint32_t i = 0; i < next; i++)
        if (!strcmp(exts[i].extensionName, VK_EXT_DEPTH_CLIP_CONTROL_EXTENSION_NAME)) clip_control = 1;
    free(exts);

    float priority = 1;
    VkDeviceQueueCreateInfo qinfo = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qinfo.queueFamilyIndex = family;
    qinfo.queueCount = 1;
    qinfo.pQueuePriorities = &priority;
    VkPhysicalDeviceDepthClipControlFeaturesEXT clip_features = {
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DEPTH_CLIP_CONTROL_FEATURES_EXT};
    clip_features.depthClipControl = VK_TRUE;
    VkPhysicalDeviceVulkan13Features f13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = VK_TRUE;
    f13.synchronization2 = VK_TRUE;
    f13.pNext = clip_control ? &clip_features : NULL;
    const char *ext_names[] = {VK_EXT_DEPTH_CLIP_CONTROL_EXTENSION_NAME};
    VkDeviceCreateInfo dinfo = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dinfo.pNext = &f13;
    dinfo.queueCreateInfoCount = 1;
    dinfo.pQueueCreateInfos = &qinfo;
    dinfo.enabledExtensionCount = clip_control ? 1 : 0;
    dinfo.ppEnabledExtensionNames = ext_names;
    VK(vkCreateDevice(pd, &dinfo, NULL, &dev));
    VkQueue queue;
    vkGetDeviceQueue(dev, family, 0, &queue);

    /* Resources: target, depth, readback, vertices, indices, uniforms. */
    const VkFormat color_format = VK_FORMAT_R32G32B32A32_SFLOAT, depth_format = VK_FORMAT_D32_SFLOAT;
    Image color = make_image(width, height, color_format,
                             VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                             VK_IMAGE_ASPECT_COLOR_BIT);
    Image depth = make_image(width, height, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                             VK_IMAGE_ASPECT_DEPTH_BIT);
    VkDeviceSize pixels_bytes = (VkDeviceSize)width * height * 16;
    Buffer readback = make_buffer(pixels_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, NULL);
    Buffer vertices = make_buffer(mesh.vertex_count * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, mesh.vertices);
    Buffer indices = make_buffer(mesh.index_count * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, mesh.indices);
    float block[68];
    fill_uniforms(&mesh, width, height, clip_control, block);
    Buffer uniforms = make_buffer(sizeof block, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, block);

    /* Descriptor set 0: the uniform block at binding 0, read by both stages. */
    VkDescriptorSetLayoutBinding binding = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                            VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, NULL};
    VkDescriptorSetLayoutCreateInfo slinfo = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    slinfo.bindingCount = 1;
    slinfo.pBindings = &binding;
    VkDescriptorSetLayout set_layout;
    VK(vkCreateDescriptorSetLayout(dev, &slinfo, NULL, &set_layout));
    VkPipelineLayoutCreateInfo plinfo = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plinfo.setLayoutCount = 1;
    plinfo.pSetLayouts = &set_layout;
    VkPipelineLayout layout;
    VK(vkCreatePipelineLayout(dev, &plinfo, NULL, &layout));
    VkDescriptorPoolSize pool_size = {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    VkDescriptorPoolCreateInfo dpinfo = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpinfo.maxSets = 1;
    dpinfo.poolSizeCount = 1;
    dpinfo.pPoolSizes = &pool_size;
    VkDescriptorPool pool;
    VK(vkCreateDescriptorPool(dev, &dpinfo, NULL, &pool));
    VkDescriptorSetAllocateInfo dsinfo = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dsinfo.descriptorPool = pool;
    dsinfo.descriptorSetCount = 1;
    dsinfo.pSetLayouts = &set_layout;
    VkDescriptorSet set;
    VK(vkAllocateDescriptorSets(dev, &dsinfo, &set));
    VkDescriptorBufferInfo binfo = {uniforms.buffer, 0, sizeof block};
    VkWriteDescriptorSet write = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    write.pBufferInfo = &binfo;
    vkUpdateDescriptorSets(dev, 1, &write, 0, NULL);

    /* The pipeline: as shadelab's for Phong_b (no culling, depth LESS, dynamic
     * viewport and scissor, dynamic rendering). */
    VkShaderModule vs = load_shader(argv[1]), fs = load_shader(argv[2]);
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, NULL, 0, VK_SHADER_STAGE_VERTEX_BIT, vs, "main", NULL},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, NULL, 0, VK_SHADER_STAGE_FRAGMENT_BIT, fs, "main", NULL},
    };
    VkVertexInputBindingDescription vbind = {0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attrs[3] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
        {2, 0, VK_FORMAT_R32G32B32_SFLOAT, 24},
    };
    VkPipelineVertexInputStateCreateInfo vinput = {VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vinput.vertexBindingDescriptionCount = 1;
    vinput.pVertexBindingDescriptions = &vbind;
    vinput.vertexAttributeDescriptionCount = 3;
    vinput.pVertexAttributeDescriptions = attrs;
    VkPipelineInputAssemblyStateCreateInfo assembly = {VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportDepthClipControlCreateInfoEXT clip = {
        VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_DEPTH_CLIP_CONTROL_CREATE_INFO_EXT};
    clip.negativeOneToOne = VK_TRUE;
    VkPipelineViewportStateCreateInfo viewport_state = {VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport_state.pNext = clip_control ? &clip : NULL;
    viewport_state.viewportCount = 1;
    viewport_state.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster = {VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1;
    VkPipelineMultisampleStateCreateInfo ms = {VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds = {VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend_att = {0};
    blend_att.colorWriteMask = 0xf;
    VkPipelineColorBlendStateCreateInfo blend = {VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = 1;
    blend.pAttachments = &blend_att;
    VkDynamicState dyn_states[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dyn = {VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dyn.dynamicStateCount = 2;
    dyn.pDynamicStates = dyn_states;
    VkPipelineRenderingCreateInfo rendering = {VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachmentFormats = &color_format;
    rendering.depthAttachmentFormat = depth_format;
    VkGraphicsPipelineCreateInfo pinfo = {VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pinfo.pNext = &rendering;
    pinfo.stageCount = 2;
    pinfo.pStages = stages;
    pinfo.pVertexInputState = &vinput;
    pinfo.pInputAssemblyState = &assembly;
    pinfo.pViewportState = &viewport_state;
    pinfo.pRasterizationState = &raster;
    pinfo.pMultisampleState = &ms;
    pinfo.pDepthStencilState = &ds;
    pinfo.pColorBlendState = &blend;
    pinfo.pDynamicState = &dyn;
    pinfo.layout = layout;
    VkPipeline pipeline;
    VK(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &pinfo, NULL, &pipeline));
    vkDestroyShaderModule(dev, vs, NULL);
    vkDestroyShaderModule(dev, fs, NULL);

    /* Record: clear, draw, copy to the readback buffer. */
    VkCommandPoolCreateInfo cpinfo = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cpinfo.queueFamilyIndex = family;
    VkCommandPool cmd_pool;
    VK(vkCreateCommandPool(dev, &cpinfo, NULL, &cmd_pool));
    VkCommandBufferAllocateInfo cbinfo = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cbinfo.commandPool = cmd_pool;
    cbinfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cbinfo.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VK(vkAllocateCommandBuffers(dev, &cbinfo, &cmd));
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK(vkBeginCommandBuffer(cmd, &begin));
    barrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
            VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, 0,
            VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    barrier(cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
            VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, 0,
            VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo color_att = {VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    color_att.imageView = color.view;
    color_att.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color_att.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    color_att.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color_att.clearValue.color = (VkClearColorValue){{0, 0, 0, 1}};
    VkRenderingAttachmentInfo depth_att = {VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth_att.imageView = depth.view;
    depth_att.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth_att.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth_att.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth_att.clearValue.depthStencil = (VkClearDepthStencilValue){1, 0};
    VkRenderingInfo rinfo = {VK_STRUCTURE_TYPE_RENDERING_INFO};
    rinfo.renderArea.extent = (VkExtent2D){width, height};
    rinfo.layerCount = 1;
    rinfo.colorAttachmentCount = 1;
    rinfo.pColorAttachments = &color_att;
    rinfo.pDepthAttachment = &depth_att;
    vkCmdBeginRendering(cmd, &rinfo);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    /* Negative height: OpenGL's +Y-up clip space lands upright. */
    VkViewport viewport = {0, (float)height, (float)width, -(float)height, 0, 1};
    VkRect2D scissor = {{0, 0}, {width, height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    VkDeviceSize zero = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices.buffer, &zero);
    vkCmdBindIndexBuffer(cmd, indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, NULL);
    vkCmdDrawIndexed(cmd, mesh.index_count, 1, 0, 0, 0);
    vkCmdEndRendering(cmd);
    barrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
            VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
            VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy region = {0};
    region.imageSubresource = (VkImageSubresourceLayers){VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = (VkExtent3D){width, height, 1};
    vkCmdCopyImageToBuffer(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &region);
    VkMemoryBarrier2 host = {VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    host.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    VkDependencyInfo host_dep = {VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    host_dep.memoryBarrierCount = 1;
    host_dep.pMemoryBarriers = &host;
    vkCmdPipelineBarrier2(cmd, &host_dep);
    VK(vkEndCommandBuffer(cmd));

    VkFenceCreateInfo finfo = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    VK(vkCreateFence(dev, &finfo, NULL, &fence));
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    VK(vkQueueSubmit(queue, 1, &submit, fence));
    VK(vkWaitForFences(dev, 1, &fence, VK_TRUE, 5000000000ull));

    write_png(argv[4], readback.mapped, width, height);

    vkDestroyFence(dev, fence, NULL);
    vkDestroyCommandPool(dev, cmd_pool, NULL);
    vkDestroyPipeline(dev, pipeline, NULL);
    vkDestroyDescriptorPool(dev, pool, NULL);
    vkDestroyPipelineLayout(dev, layout, NULL);
    vkDestroyDescriptorSetLayout(dev, set_layout, NULL);
    destroy_buffer(&uniforms);
    destroy_buffer(&indices);
    destroy_buffer(&vertices);
    destroy_buffer(&readback);
    destroy_image(&depth);
    destroy_image(&color);
    vkDestroyDevice(dev, NULL);
    if (validate) {
        PFN_vkDestroyDebugUtilsMessengerEXT destroy =
            (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT");
        destroy(instance, messenger, NULL);
    }
    vkDestroyInstance(instance, NULL);
    free(mesh.vertices);
    free(mesh.indices);
    printf("%s\n", argv[4]);
    return validation_messages ? 1 : 0;
}
