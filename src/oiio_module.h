// The plain C interface of libaoval_oiio.so, the module that holds every use of OpenImageIO
// (texture decoding, colour maps, PNG encoding). Loaded on first use by image_codec.cpp, so that
// a process that never touches a PNG does not pay for the ~260 libraries OpenImageIO pulls in.
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

// Raised whenever a function's signature or meaning changes; the loader refuses other versions.
#define AO_OIIO_ABI_VERSION 1
// The one symbol the module exports: returns its table of functions (never NULL).
#define AO_OIIO_ENTRY_POINT "aoval_oiio_api"

typedef struct AoOiioReader AoOiioReader;  // an opened image (owned by the module)

typedef struct AoOiioImageInfo {
  int width, height, depth;  // of subimage 0, MIP level 0
  int channels;
  int alphaChannel;  // the channel OpenImageIO's roles name alpha; -1 when none
} AoOiioImageInfo;

// Receives encoded bytes, possibly in several calls.
typedef void (*AoOiioSink)(void* context, const unsigned char* bytes, size_t size);

// Functions returning int return 1 on success and 0 on failure; pointer-returning ones return
// NULL on failure. After a failure, lastError() gives OpenImageIO's message for this thread
// (possibly ""), valid until the next call from the same thread. No function throws.
typedef struct AoOiioApi {
  int abiVersion;  // AO_OIIO_ABI_VERSION
  const char* (*lastError)(void);
  // Opens a file, or `size` encoded bytes whose format the file name `formatHint` names (its
  // extension picks the decoder, e.g. "memory.png"). `data` must outlive the reader.
  AoOiioReader* (*openFile)(const char* path);
  AoOiioReader* (*openMemory)(const char* formatHint, const unsigned char* data, size_t size);
  void (*info)(const AoOiioReader* reader, AoOiioImageInfo* info);
  // Reads one channel of subimage 0, MIP level 0 as width * height floats, row-major from the top.
  int (*readChannel)(AoOiioReader* reader, int channel, float* out);
  void (*close)(AoOiioReader* reader);  // accepts NULL
  // OpenImageIO's color_map of `unit` (width * height floats, 0..1) to linear RGB (width * height
  // * 3 floats): the named map when `mapName` is not NULL, else `knotCount` linear RGB knots.
  int (*colorMap)(const float* unit, int width, int height, const char* mapName, const float* knots, int knotCount,
                  float* rgb);
  // OpenImageIO's colorconvert "linear" -> "sRGB" of width * height * 3 floats, in place.
  int (*linearToSrgb)(float* rgb, int width, int height);
  // An 8-bit PNG of width * height * channels interleaved floats in [0, 1] (OpenImageIO's float
  // to uint8 rounding), handed to `sink`.
  int (*encodePng)(const float* pixels, int width, int height, int channels, AoOiioSink sink, void* context);
} AoOiioApi;

typedef const AoOiioApi* (*AoOiioEntryPoint)(void);

#ifdef __cplusplus
}
#endif
