// Loads a folder of labelled images for ingestion. Two layouts:
//   DIR/labels.csv   header `file,label` with optional `context_id` and `mask` columns (paths relative
//                    to DIR); label may be empty for unlabelled shared-context observations.
//   DIR/<label>/*    one folder per label; a file X.<ext> may have a mask X_mask.<ext> beside it.
// Without a context_id the file name without its extension is the context id. A file that cannot be
// used (unreadable or corrupt, another size than the others, an empty mask, a mask of another size)
// is skipped with its reason; loading goes on. Thread-safe (no shared state).
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/status.h"
#include "features/image.h"

namespace rmx::features {

struct LoadedImage {
  std::string path;
  std::string label;
  std::string context_id;
  Image image;       // mask all 255 when the file has none
  bool has_mask = false;
};

struct SkippedFile {
  std::string path;
  std::string reason;
};

struct ImageFolder {
  int width = 0, height = 0;  // the size every loaded image has
  bool masks = false;         // at least one image has a mask: the geometry gets a mask channel
  std::vector<LoadedImage> images;
  std::vector<SkippedFile> skipped;

  ImageGeometry geometry() const { return {width, height, masks ? 4 : 3}; }
  // The images as dataset rows (features PixelNames(geometry())); labels and context ids kept.
  core::Dataset ToDataset() const;
};

// `width`/`height` 0: the size of the first readable image is the expected size. kNotFound when DIR
// does not exist; kInvalidArgument when labels.csv lacks its `file` or `label` column. A folder with
// no usable image is not an error (images empty, skipped says why).
Result<ImageFolder> LoadImageFolder(const std::string& dir, int width = 0, int height = 0);

}  // namespace rmx::features
