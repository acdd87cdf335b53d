#include "frames.h"

#include <hdf5.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "roadschool/core/types.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {
namespace fs = std::filesystem;

std::string BevLayout::Text() const {
  return std::to_string(channels) + "x" + std::to_string(height) + "x" + std::to_string(width) + "/max" +
         std::to_string(pool);
}

bool ParseBevLayout(const std::string& text, BevLayout* out) {
  BevLayout l;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%dx%d/max%d%c", &l.channels, &l.height, &l.width, &l.pool, &tail) != 4) {
    return false;
  }
  if (l.channels < 1 || l.channels > 16 || (l.pool != 1 && l.pool != 2 && l.pool != 4) || l.height < l.pool ||
      l.width < l.pool || l.height % l.pool || l.width % l.pool || l.height > 1024 || l.width > 1024) {
    return false;
  }
  *out = l;
  return true;
}

void PackBev(const uint8_t* bev, const BevLayout& layout, uint16_t* out) {
  const int p = layout.pool, rows = layout.rows(), cols = layout.cols();
  std::fill(out, out + layout.cells(), uint16_t{0});
  for (int ch = 0; ch < layout.channels; ++ch) {
    const uint8_t* plane = bev + static_cast<size_t>(ch) * layout.height * layout.width;
    const uint16_t bit = static_cast<uint16_t>(1u << ch);
    for (int r = 0; r < rows * p; ++r) {
      const uint8_t* row = plane + static_cast<size_t>(r) * layout.width;
      uint16_t* o = out + static_cast<size_t>(r / p) * cols;
      for (int c = 0; c < cols * p; ++c) {
        if (row[c]) o[c / p] |= bit;
      }
    }
  }
}

void Downsample2x(const uint8_t* rgb, int width, int height, uint8_t* out) {
  const int w2 = width / 2, h2 = height / 2;
  for (int r = 0; r < h2; ++r) {
    const uint8_t* a = rgb + static_cast<size_t>(2 * r) * width * 3;
    const uint8_t* b = a + static_cast<size_t>(width) * 3;
    uint8_t* o = out + static_cast<size_t>(r) * w2 * 3;
    for (int c = 0; c < w2; ++c) {
      for (int k = 0; k < 3; ++k) {
        const int i = 6 * c + k;
        o[3 * c + k] = static_cast<uint8_t>((a[i] + a[i + 3] + b[i] + b[i + 3] + 2) / 4);
      }
    }
  }
}

namespace {

// one open episode file; every read checks its shape
struct Episode {
  hid_t file = -1;
  std::string path;
  explicit Episode(const std::string& p) : path(p) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw InputError(p + ": not an HDF5 episode file (roadschool collect writes them)");
  }
  ~Episode() {
    if (file >= 0) H5Fclose(file);
  }
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  std::vector<hsize_t> Shape(const char* name) const {
    const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
    if (set < 0) throw InputError(path + ": no dataset '" + name + "' (see docs/datasets.md)");
    const hid_t space = H5Dget_space(set);
    std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Sclose(space);
    H5Dclose(set);
    return dims;
  }
  // a column a student option needs: there (else the data is older than it) and [frames, row...]
  void RequireColumn(const char* name, hsize_t frames, const std::vector<hsize_t>& row, const char* option) const {
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0) {
      throw InputError(path + ": no " + name + " (collected before it: collect it again, or train with " + option +
                       " 0)");
    }
    std::vector<hsize_t> want = {frames};
    want.insert(want.end(), row.begin(), row.end());
    if (Shape(name) != want) {
      std::string dims;
      for (hsize_t d : row) dims += ", " + std::to_string(d);
      throw InputError(path + ": " + name + " must be [N" + dims + "]");
    }
  }
  // [bytes] the dataset's storage in the file (compressed)
  hsize_t StorageBytes(const char* name) const {
    const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
    const hsize_t bytes = set >= 0 ? H5Dget_storage_size(set) : 0;
    if (set >= 0) H5Dclose(set);
    return bytes;
  }
  // rows [start, start + count) of `name` into out (as `type`)
  void Read(const char* name, hid_t type, hsize_t start, hsize_t count, void* out) const {
    const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
    const hid_t fspace = H5Dget_space(set);
    std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(fspace)));
    H5Sget_simple_extent_dims(fspace, dims.data(), nullptr);
    std::vector<hsize_t> off(dims.size(), 0), cnt = dims;
    off[0] = start, cnt[0] = count;
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, off.data(), nullptr, cnt.data(), nullptr);
    const hid_t mspace = H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr);
    const herr_t err = H5Dread(set, type, mspace, fspace, H5P_DEFAULT, out);
    H5Sclose(mspace);
    H5Sclose(fspace);
    H5Dclose(set);
    if (err < 0) throw InputError(path + ": reading '" + name + "' failed (truncated file?)");
  }
};

// the camera's frames [start, start + n) as their stored chunks, appended to `packed` (a frame a
// chunk, deflate and the shuffle filter, which does nothing to bytes: as EpisodeWriter writes them)
void ReadChunks(const Episode& ep, hsize_t start, hsize_t n, std::vector<uint8_t>* packed,
                std::vector<uint64_t>* at) {
  const hid_t set = H5Dopen2(ep.file, "camera/front", H5P_DEFAULT);
  const hid_t dcpl = H5Dget_create_plist(set);
  hsize_t chunk[4] = {0, 0, 0, 0};
  bool deflated = H5Pget_layout(dcpl) == H5D_CHUNKED && H5Pget_chunk(dcpl, 4, chunk) == 4 && chunk[0] == 1;
  for (int f = 0; deflated && f < H5Pget_nfilters(dcpl); ++f) {
    unsigned flags = 0, config = 0;
    size_t values = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &values, nullptr, 0, nullptr, &config);
    deflated = id == H5Z_FILTER_DEFLATE || id == H5Z_FILTER_SHUFFLE;
  }
  H5Pclose(dcpl);
  if (!deflated) {
    H5Dclose(set);
    throw InputError(ep.path + ": camera/front is not stored a deflated frame a chunk (as roadschool collect "
                     "writes it): train it with --frames raw");
  }
  for (hsize_t k = start; k < start + n; ++k) {
    const hsize_t offset[4] = {k, 0, 0, 0};
    hsize_t bytes = 0;
    uint32_t mask = 0;
    const size_t base = packed->size();
    if (H5Dget_chunk_storage_size(set, offset, &bytes) >= 0) {
      packed->resize(base + bytes);
      if (H5Dread_chunk(set, H5P_DEFAULT, offset, &mask, packed->data() + base) >= 0 && mask == 0) {
        at->push_back(packed->size());
        continue;
      }
    }
    H5Dclose(set);
    throw InputError(ep.path + ": reading camera/front's frame " + std::to_string(k) + " failed (truncated file?)");
  }
  H5Dclose(set);
}

// the decoder's targets of one BEV [13, 192, 192]: the chosen channels, max-pooled 4 x 4, as 0/1
void PoolBev(const uint8_t* bev, uint8_t* out) {
  constexpr int kIn = kBevSize * kBevPool;
  for (int t = 0; t < kBevTargets; ++t) {
    const uint8_t* ch = bev + static_cast<size_t>(kBevChannels[t]) * kIn * kIn;
    uint8_t* o = out + static_cast<size_t>(t) * kBevSize * kBevSize;
    for (int r = 0; r < kBevSize; ++r) {
      for (int c = 0; c < kBevSize; ++c) {
        uint8_t any = 0;
        for (int dr = 0; dr < kBevPool; ++dr) {
          const uint8_t* row = ch + static_cast<size_t>(r * kBevPool + dr) * kIn + c * kBevPool;
          for (int dc = 0; dc < kBevPool; ++dc) any |= row[dc];
        }
        o[r * kBevSize + c] = any ? 1 : 0;
      }
    }
  }
}

// the episode's whole BEV, checked against the teacher's layout, packed (PackBev) into out
void ReadBevBits(const Episode& ep, hsize_t frames, hsize_t n, const BevLayout& layout, uint16_t* out) {
  const std::vector<hsize_t> b = ep.Shape("bev");
  if (b.size() != 4 || b[0] != frames || b[1] != static_cast<hsize_t>(layout.channels) ||
      b[2] != static_cast<hsize_t>(layout.height) || b[3] != static_cast<hsize_t>(layout.width)) {
    std::string dims;
    for (size_t k = 1; k < b.size(); ++k) dims += (k > 1 ? "x" : "") + std::to_string(b[k]);
    throw InputError(ep.path + ": its bev is " + dims + "; the BEV teacher's layout is " + layout.Text() +
                     " (collect the data with this roadschool, or train the teacher on it)");
  }
  const size_t one = static_cast<size_t>(b[1] * b[2] * b[3]);
  std::vector<uint8_t> block;
  const hsize_t chunk = 32;
  for (hsize_t s = 0; s < n; s += chunk) {
    const hsize_t c = std::min(chunk, n - s);
    block.resize(c * one);
    ep.Read("bev", H5T_NATIVE_UINT8, s, c, block.data());
    for (hsize_t k = 0; k < c; ++k) PackBev(block.data() + k * one, layout, out + (s + k) * layout.cells());
  }
}

}  // namespace

void FrameSet::Image(int64_t i, uint8_t* out, std::vector<uint8_t>* scratch) const {
  const size_t bytes = static_cast<size_t>(width) * height * 3;
  if (!compressed) {
    std::memcpy(out, image(i), bytes);
    return;
  }
  const bool half = width != kCameraWidth;
  constexpr size_t kFull = static_cast<size_t>(kCameraWidth) * kCameraHeight * 3;
  if (half) scratch->resize(kFull);
  uLongf size = kFull;
  const uint64_t a = packed_at[static_cast<size_t>(i)], b = packed_at[static_cast<size_t>(i) + 1];
  if (uncompress(half ? scratch->data() : out, &size, packed.data() + a, b - a) != Z_OK || size != kFull) {
    throw InputError(episode_files.at(static_cast<size_t>(episode[static_cast<size_t>(i)])) +
                     ": a camera/front frame does not inflate (corrupt file?)");
  }
  if (half) Downsample2x(scratch->data(), kCameraWidth, kCameraHeight, out);
}

std::vector<std::string> EpisodeFiles(const std::vector<std::string>& folders) {
  std::vector<std::string> files;
  for (const std::string& f : folders) {
    if (fs::is_regular_file(f) && fs::path(f).extension() == ".h5") {  // one episode file
      files.push_back(f);
      continue;
    }
    if (!fs::is_directory(f)) throw InputError(f + ": no such dataset folder (make one with roadschool collect)");
    std::vector<std::string> here;
    for (const fs::directory_entry& e : fs::directory_iterator(f)) {
      if (e.path().extension() == ".h5") here.push_back(e.path().string());
    }
    if (here.empty()) throw InputError(f + ": no .h5 episodes in the folder (make them with roadschool collect)");
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
  }
  return files;
}

BevLayout DataBevLayout(const std::vector<std::string>& folders, int pool) {
  const std::vector<std::string> files = EpisodeFiles(folders);
  if (files.empty()) throw InputError("give at least one --data folder");
  const Episode ep(files.front());
  const std::vector<hsize_t> b = ep.Shape("bev");
  BevLayout l;
  if (b.size() == 4) l.channels = static_cast<int>(b[1]), l.height = static_cast<int>(b[2]), l.width = static_cast<int>(b[3]);
  l.pool = pool;
  if (b.size() != 4 || !ParseBevLayout(l.Text(), &l)) {
    throw InputError(files.front() + ": its bev is not [N, C, H, W] of at most 16 channels and a size the pool (" +
                     std::to_string(pool) + ") divides: no BEV teacher reads it");
  }
  return l;
}

FrameSet LoadFrames(const std::vector<std::string>& folders, int64_t max_frames, int width, int height,
                    bool bev, bool radar, bool tele, bool compressed, const BevLayout* teacher_bev,
                    bool camera) {
  compressed = compressed && camera;
  const bool half = width == kCameraWidth / 2 && height == kCameraHeight / 2;
  if (!half && (width != kCameraWidth || height != kCameraHeight)) {
    throw InputError("student frames of " + std::to_string(width) + "x" + std::to_string(height) + ": the camera is " +
                     std::to_string(kCameraWidth) + "x" + std::to_string(kCameraHeight) + " (full) or half of it");
  }
  const std::vector<std::string> files = EpisodeFiles(folders);
  // first the episodes' lengths (checking their shapes), so every array is allocated once: grown
  // an episode at a time, the image array's reallocations doubled the loader's peak memory
  std::vector<std::pair<std::string, hsize_t>> episodes;
  size_t total = 0, packed_bytes = 0;
  for (const std::string& path : files) {
    if (max_frames > 0 && total >= static_cast<size_t>(max_frames)) break;
    const Episode ep(path);
    const std::vector<hsize_t> cam = ep.Shape("camera/front");
    if (cam.size() != 4 || cam[1] != kCameraHeight || cam[2] != kCameraWidth || cam[3] != 3) {
      throw InputError(path + ": camera/front must be [N, " + std::to_string(kCameraHeight) + ", " +
                       std::to_string(kCameraWidth) + ", 3]");
    }
    const std::vector<hsize_t> wp = ep.Shape("teacher/waypoints");
    if (wp.size() != 3 || wp[1] != kWaypoints || wp[2] != 2) {
      throw InputError(path + ": teacher/waypoints must be [N, " + std::to_string(kWaypoints) + ", 2]");
    }
    if (bev) {
      const std::vector<hsize_t> b = ep.Shape("bev");
      constexpr hsize_t kIn = kBevSize * kBevPool;
      if (b.size() != 4 || b[0] != cam[0] || b[1] <= static_cast<hsize_t>(kBevChannels[kBevTargets - 1]) ||
          b[2] != kIn || b[3] != kIn) {
        throw InputError(path + ": bev must be [N, 13, 192, 192] for --bev-aux 1 (or train without it)");
      }
    }
    if (radar) ep.RequireColumn("measurements/radar", cam[0], {kRadarValues / 2, 2}, "--radar");
    if (tele) ep.RequireColumn("camera/tele", cam[0], {kTeleHeight, kTeleWidth, 3}, "--tele");
    hsize_t n = cam[0];
    if (max_frames > 0) n = std::min<hsize_t>(n, static_cast<hsize_t>(max_frames) - total);
    if (n == 0) continue;
    episodes.emplace_back(path, n);
    total += n;
    if (compressed) packed_bytes += ep.StorageBytes("camera/front");
  }
  FrameSet set;
  set.width = width, set.height = height;
  const size_t frame_bytes = static_cast<size_t>(width) * height * 3;
  set.speed.resize(total);
  set.command.resize(total);
  set.target.resize(2 * total);
  set.waypoints.resize(2 * kWaypoints * total);
  if (radar) set.radar.resize(kRadarValues * total);
  set.light.resize(total);
  set.reason.resize(total);
  set.controls.resize(3 * total);
  set.compressed = compressed;
  if (compressed) {
    set.packed_at.reserve(total + 1);
    set.packed.reserve(packed_bytes);  // once: grown, its reallocations would double the peak
    set.packed_at.push_back(0);
  } else if (camera) {
    set.images.resize(total * frame_bytes);
  }
  if (teacher_bev) set.teacher_bev = *teacher_bev, set.bev_bits.resize(total * teacher_bev->cells());
  if (bev) set.bev.resize(total * kBevTargetBytes);
  if (tele) set.tele.resize(total * kTeleBytes);
  set.episode.reserve(total);
  set.first.reserve(total);
  std::vector<uint8_t> block;
  size_t base = 0;
  for (const auto& [path, n] : episodes) {
    const Episode ep(path);
    const int32_t index = static_cast<int32_t>(set.episode_files.size());
    set.episode_files.push_back(path);
    ep.Read("measurements/speed", H5T_NATIVE_FLOAT, 0, n, set.speed.data() + base);
    ep.Read("measurements/command", H5T_NATIVE_INT8, 0, n, set.command.data() + base);
    ep.Read("measurements/target_point", H5T_NATIVE_FLOAT, 0, n, set.target.data() + 2 * base);
    ep.Read("teacher/waypoints", H5T_NATIVE_FLOAT, 0, n, set.waypoints.data() + 2 * kWaypoints * base);
    if (radar) ep.Read("measurements/radar", H5T_NATIVE_FLOAT, 0, n, set.radar.data() + kRadarValues * base);
    if (tele) ep.Read("camera/tele", H5T_NATIVE_UINT8, 0, n, set.tele.data() + kTeleBytes * base);
    ep.Read("measurements/light_ahead", H5T_NATIVE_INT8, 0, n, set.light.data() + base);
    ep.Read("teacher/reason", H5T_NATIVE_INT8, 0, n, set.reason.data() + base);
    ep.Read("teacher/controls", H5T_NATIVE_FLOAT, 0, n, set.controls.data() + 3 * base);
    const hsize_t chunk = 64;
    const size_t full = static_cast<size_t>(kCameraHeight) * kCameraWidth * 3;
    if (compressed) ReadChunks(ep, 0, n, &set.packed, &set.packed_at);
    if (teacher_bev) {
      ReadBevBits(ep, ep.Shape("camera/front")[0], n, *teacher_bev, set.bev_bits.data() + base * teacher_bev->cells());
    }
    for (hsize_t s = 0; camera && !compressed && s < n; s += chunk) {
      const hsize_t c = std::min(chunk, n - s);
      uint8_t* out = set.images.data() + (base + s) * frame_bytes;
      if (!half) {  // the camera as it is: straight into place
        ep.Read("camera/front", H5T_NATIVE_UINT8, s, c, out);
        continue;
      }
      block.resize(c * full);
      ep.Read("camera/front", H5T_NATIVE_UINT8, s, c, block.data());
      for (hsize_t k = 0; k < c; ++k) {
        Downsample2x(block.data() + k * full, kCameraWidth, kCameraHeight, out + k * frame_bytes);
      }
    }
    if (bev) {
      std::vector<hsize_t> shape = ep.Shape("bev");
      const size_t one = static_cast<size_t>(shape[1] * shape[2] * shape[3]);
      for (hsize_t s = 0; s < n; s += chunk) {
        const hsize_t c = std::min(chunk, n - s);
        block.resize(c * one);
        ep.Read("bev", H5T_NATIVE_UINT8, s, c, block.data());
        for (hsize_t k = 0; k < c; ++k) PoolBev(block.data() + k * one, set.bev.data() + (base + s + k) * kBevTargetBytes);
      }
    }
    for (hsize_t k = 0; k < n; ++k) {
      set.episode.push_back(index);
      set.first.push_back(static_cast<int64_t>(base));
    }
    base += n;
  }
  return set;
}

}  // namespace roadschool::learn
