#include "roadschool/learn/dataset.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "roadschool/core/types.h"

namespace roadschool::learn {
namespace {

// an extendible dataset of `type` with rows of shape `row`, one chunk a row
struct Column {
  hid_t set = -1;
  hid_t type = -1;
  std::vector<hsize_t> row;

  void Create(hid_t file, const char* name, hid_t t, std::vector<hsize_t> shape, bool compress) {
    type = t;
    row = std::move(shape);
    std::vector<hsize_t> dims = {0}, max = {H5S_UNLIMITED}, chunk = {1};
    for (hsize_t d : row) dims.push_back(d), max.push_back(d), chunk.push_back(d);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data());
    const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_obj_track_times(props, 0);  // no timestamps: the same episode gives the same bytes
    if (compress) {
      H5Pset_shuffle(props);
      H5Pset_deflate(props, 1);
    }
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    set = H5Dcreate2(file, name, type, space, lcpl, props, H5P_DEFAULT);
    H5Pclose(lcpl);
    H5Pclose(props);
    H5Sclose(space);
  }

  bool Append(hsize_t n, const void* data) {
    std::vector<hsize_t> size = {n + 1}, start = {n}, count = {1};
    for (hsize_t d : row) size.push_back(d), start.push_back(0), count.push_back(d);
    if (H5Dset_extent(set, size.data()) < 0) return false;
    const hid_t file_space = H5Dget_space(set);
    H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    const hid_t mem_space = H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr);
    const herr_t err = H5Dwrite(set, type, mem_space, file_space, H5P_DEFAULT, data);
    H5Sclose(mem_space);
    H5Sclose(file_space);
    return err >= 0;
  }

  bool open() const { return set >= 0; }
  void Close() {
    if (set >= 0) H5Dclose(set);
    set = -1;
  }
};

void Attr(hid_t obj, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, value.empty() ? "" : value.c_str());
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

void Attr(hid_t obj, const char* name, int64_t value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &value);
  H5Aclose(a);
  H5Sclose(space);
}

void Attr(hid_t obj, const char* name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(a);
  H5Sclose(space);
}

}  // namespace

struct EpisodeWriter::Impl {
  hid_t file = -1;
  Column camera, tele, bev, speed, command, target, radar, light, controls, waypoints, reason, noise, driver;
  void CloseColumns() {
    for (Column* c : {&camera, &tele, &bev, &speed, &command, &target, &radar, &light, &controls, &waypoints, &reason,
                      &noise, &driver}) {
      c->Close();
    }
  }
};

EpisodeWriter::EpisodeWriter(const std::string& path, const EpisodeMeta& m)
    : impl_(std::make_unique<Impl>()), path_(path) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as codes, reported by us
  Impl& d = *impl_;
  d.file = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (d.file < 0) throw InputError(path + ": cannot create the episode file (is the folder writable?)");
  const hsize_t ch = m.camera_height, cw = m.camera_width;
  d.camera.Create(d.file, "camera/front", H5T_NATIVE_UINT8, {ch, cw, 3}, true);
  if (m.tele_width > 0) {
    const hsize_t th = m.tele_height, tw = m.tele_width;
    d.tele.Create(d.file, "camera/tele", H5T_NATIVE_UINT8, {th, tw, 3}, true);
  }
  d.bev.Create(d.file, "bev", H5T_NATIVE_UINT8,
               {static_cast<hsize_t>(m.bev_channels), static_cast<hsize_t>(m.bev_height),
                static_cast<hsize_t>(m.bev_width)},
               true);
  d.speed.Create(d.file, "measurements/speed", H5T_NATIVE_FLOAT, {}, false);
  d.command.Create(d.file, "measurements/command", H5T_NATIVE_INT8, {}, false);
  d.target.Create(d.file, "measurements/target_point", H5T_NATIVE_FLOAT, {2}, false);
  d.radar.Create(d.file, "measurements/radar", H5T_NATIVE_FLOAT, {agents::kRadarSectors, 2}, false);
  d.light.Create(d.file, "measurements/light_ahead", H5T_NATIVE_INT8, {}, false);
  d.controls.Create(d.file, "teacher/controls", H5T_NATIVE_FLOAT, {3}, false);
  d.waypoints.Create(d.file, "teacher/waypoints", H5T_NATIVE_FLOAT, {static_cast<hsize_t>(m.waypoints), 2}, false);
  d.reason.Create(d.file, "teacher/reason", H5T_NATIVE_INT8, {}, false);
  d.noise.Create(d.file, "noise", H5T_NATIVE_INT8, {}, false);
  d.driver.Create(d.file, "driver", H5T_NATIVE_INT8, {}, false);
  const hid_t root = H5Gopen2(d.file, "/", H5P_DEFAULT);
  Attr(root, "format", "roadschool episode 1");
  Attr(root, "suite", m.suite);
  Attr(root, "route", m.route);
  Attr(root, "map", m.map);
  Attr(root, "condition", m.condition);
  Attr(root, "agent", m.agent);
  Attr(root, "seed", static_cast<double>(m.seed));
  Attr(root, "repetition", static_cast<int64_t>(m.repetition));
  Attr(root, "dt_s", m.dt_s);
  Attr(root, "config", m.config_json);
  H5Gclose(root);
}

EpisodeWriter::~EpisodeWriter() {
  Impl& d = *impl_;
  if (d.file >= 0) {
    d.CloseColumns();
    H5Fclose(d.file);
  }
  if (!published_) {  // never published: the temporary goes, nothing half-written is left
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void EpisodeWriter::Append(const Sample& s) {
  Impl& d = *impl_;
  const hsize_t n = static_cast<hsize_t>(steps_);
  if (d.tele.open() && !s.tele) throw InputError(path_ + ": the episode records the tele camera; no image given");
  const bool ok = d.camera.Append(n, s.camera) && (!d.tele.open() || d.tele.Append(n, s.tele)) &&
                  d.bev.Append(n, s.bev) && d.speed.Append(n, &s.speed_mps) &&
                  d.command.Append(n, &s.command) && d.target.Append(n, s.target_point) &&
                  d.radar.Append(n, s.radar) &&
                  d.light.Append(n, &s.light_ahead) && d.controls.Append(n, s.controls) &&
                  d.waypoints.Append(n, s.waypoints) && d.reason.Append(n, &s.reason) &&
                  d.noise.Append(n, &s.noise) && d.driver.Append(n, &s.driver);
  if (!ok) throw InputError(path_ + ": writing the episode failed (disk full?)");
  ++steps_;
}

void EpisodeWriter::SetEnd(const std::string& teacher_style, const std::string& events_json) {
  if (impl_->file < 0) throw std::logic_error(path_ + ": SetEnd after the episode file was finished");
  teacher_style_ = teacher_style;
  events_json_ = events_json;
}

void EpisodeWriter::Close() {
  Finish();
  Publish();
}

void EpisodeWriter::Finish() {
  Impl& d = *impl_;
  if (d.file < 0) return;
  // the attributes known at the episode's end, before the file closes
  const hid_t root = H5Gopen2(d.file, "/", H5P_DEFAULT);
  Attr(root, "teacher_style", teacher_style_);
  Attr(root, "events", events_json_);
  H5Gclose(root);
  d.CloseColumns();
  const herr_t err = H5Fclose(d.file);
  d.file = -1;
  if (err < 0) throw InputError(path_ + ": closing the episode file failed");
}

void EpisodeWriter::Publish() {
  Finish();
  if (published_) return;
  // never over an existing name, even one another writer raced to: rename with RENAME_NOREPLACE,
  // or on file systems without it a hard link (which also fails if the name exists)
  if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, path_.c_str(), RENAME_NOREPLACE) != 0) {
    if (errno == EEXIST) throw InputError(path_ + ": exists already; an episode file is never replaced");
    if (::link(tmp_.c_str(), path_.c_str()) != 0) {
      if (errno == EEXIST) throw InputError(path_ + ": exists already; an episode file is never replaced");
      throw InputError(path_ + ": cannot move the episode into place (" + std::strerror(errno) + ")");
    }
    ::unlink(tmp_.c_str());
  }
  published_ = true;
}

namespace {

// a root attribute as text (fixed-length as ours, or variable-length as h5py writes); "" when absent
std::string TextAttr(hid_t root, const char* name, const std::string& path) {
  if (H5Aexists(root, name) <= 0) return "";
  const hid_t a = H5Aopen(root, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  std::string out;
  herr_t err = -1;
  if (H5Tget_class(type) == H5T_STRING) {
    const hid_t mem = H5Tcopy(type);
    if (H5Tis_variable_str(type) > 0) {
      char* text = nullptr;
      err = H5Aread(a, mem, &text);
      if (err >= 0 && text) out = text;
      if (err >= 0) {
        const hid_t space = H5Aget_space(a);
        H5Dvlen_reclaim(mem, space, H5P_DEFAULT, &text);
        H5Sclose(space);
      }
    } else {
      std::vector<char> buf(H5Tget_size(type) + 1, '\0');
      err = H5Aread(a, mem, buf.data());
      out.assign(buf.data());  // up to the first NUL (ours end in one; h5py's may be padded)
    }
    H5Tclose(mem);
  }
  H5Tclose(type);
  H5Aclose(a);
  if (err < 0) throw InputError(path + ": attribute '" + name + "' is not text (see docs/datasets.md)");
  return out;
}

// a numeric root attribute as `mem_type` into `out`; false when absent
bool NumberAttr(hid_t root, const char* name, hid_t mem_type, void* out) {
  if (H5Aexists(root, name) <= 0) return false;
  const hid_t a = H5Aopen(root, name, H5P_DEFAULT);
  const herr_t err = H5Aread(a, mem_type, out);
  H5Aclose(a);
  return err >= 0;
}

// the dimensions of a dataset (empty when absent)
std::vector<hsize_t> ShapeOf(hid_t file, const char* name) {
  // each link of the path must exist before the next is asked for
  const std::string full = name;
  for (size_t at = full.find('/'); at != std::string::npos; at = full.find('/', at + 1)) {
    if (H5Lexists(file, full.substr(0, at).c_str(), H5P_DEFAULT) <= 0) return {};
  }
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return {};
  const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
  if (set < 0) return {};
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(0, H5Sget_simple_extent_ndims(space))));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(set);
  return dims;
}

}  // namespace

EpisodeMeta ReadEpisodeMeta(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(path + ": not an HDF5 episode file (roadschool collect writes them)");
  EpisodeMeta m;
  const hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
  try {
    const std::string format = TextAttr(root, "format", path);
    if (format.rfind("roadschool episode", 0) != 0) {
      throw InputError(path +
                       ": no 'format' attribute of a roadschool episode (roadschool collect writes them)");
    }
    m.suite = TextAttr(root, "suite", path);
    m.route = TextAttr(root, "route", path);
    m.map = TextAttr(root, "map", path);
    m.condition = TextAttr(root, "condition", path);
    m.agent = TextAttr(root, "agent", path);
    m.config_json = TextAttr(root, "config", path);
    m.teacher_style = TextAttr(root, "teacher_style", path);
    m.events_json = TextAttr(root, "events", path);
  } catch (...) {
    H5Gclose(root);
    H5Fclose(file);
    throw;
  }
  double seed = 0;
  int64_t repetition = 0;
  if (NumberAttr(root, "seed", H5T_NATIVE_DOUBLE, &seed)) m.seed = static_cast<uint64_t>(seed);
  if (NumberAttr(root, "repetition", H5T_NATIVE_INT64, &repetition)) {
    m.repetition = static_cast<int>(repetition);
  }
  NumberAttr(root, "dt_s", H5T_NATIVE_DOUBLE, &m.dt_s);
  H5Gclose(root);
  const std::vector<hsize_t> cam = ShapeOf(file, "camera/front"), tele = ShapeOf(file, "camera/tele"),
                             bev = ShapeOf(file, "bev"), wp = ShapeOf(file, "teacher/waypoints");
  if (cam.size() == 4) m.camera_height = static_cast<int>(cam[1]), m.camera_width = static_cast<int>(cam[2]);
  if (tele.size() == 4) m.tele_height = static_cast<int>(tele[1]), m.tele_width = static_cast<int>(tele[2]);
  if (bev.size() == 4) {
    m.bev_channels = static_cast<int>(bev[1]), m.bev_height = static_cast<int>(bev[2]);
    m.bev_width = static_cast<int>(bev[3]);
  }
  if (wp.size() == 3) m.waypoints = static_cast<int>(wp[1]);
  H5Fclose(file);
  return m;
}

}  // namespace roadschool::learn
