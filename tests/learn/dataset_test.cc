// Datasets as users open them: h5py (Debian's python3-h5py), no roadschool code.

#include "roadschool/learn/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "roadschool/agents/observer.h"
#include "roadschool/io/suite.h"
#include "roadschool/learn/collect.h"
#include "roadschool/planner/style.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::ScratchDir;
using roadschool::testing::Source;

// runs `script` with Debian's python3 (h5py, numpy) and `args`; what it printed, and whether it exited 0
std::pair<bool, std::string> Python(const fs::path& dir, const std::string& script, const std::string& args) {
  const fs::path file = dir / "check.py";
  std::ofstream(file) << script;
  const std::string cmd = "/usr/bin/python3 " + file.string() + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[512];
  std::string out;
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  return {pclose(pipe) == 0, out};
}

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Collect, WritesEpisodesThatH5pyReads) {
  const ScratchDir scratch("collect");
  const fs::path dir = scratch / "data", one = scratch / "one";
  const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + dir.string() +
                        " --max-steps 60 --jobs 2");
  ASSERT_EQ(r.code, 0) << r.out;
  // the same data, bit for bit, from one worker
  const auto r1 = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + one.string() +
                         " --max-steps 60 --jobs 1");
  ASSERT_EQ(r1.code, 0) << r1.out;
  ASSERT_TRUE(fs::exists(dir / "manifest.json"));
  // a Python user's view of the data
  const fs::path script = dir / "check.py";
  std::ofstream(script) << R"(import json, sys, h5py, numpy as np
d = sys.argv[1]
m = json.load(open(d + '/manifest.json'))
assert m['episodes_count'] == 3 and m['frames'] == 180, m
for e in m['episodes']:
    f = h5py.File(d + '/' + e['file'], 'r')
    T = e['frames']
    assert f['camera/front'].shape == (T, 144, 256, 3) and f['camera/front'].dtype == np.uint8
    assert f['bev'].shape[0] == T and f['bev'].shape[1] == 13 and f['bev'].dtype == np.uint8
    assert f['teacher/waypoints'].shape == (T, 8, 2)
    c = f['teacher/controls'][:]
    assert c.shape == (T, 3) and (c[:, 0] >= -1).all() and (c[:, 0] <= 1).all() and (c[:, 1:] >= 0).all()
    assert (f['measurements/speed'][:] >= -0.1).all()
    assert f['camera/front'][T - 1].std() > 5, 'a blank picture'
    assert f['camera/tele'].shape == (T, 72, 128, 3) and f['camera/tele'].dtype == np.uint8
    assert f['camera/tele'][T - 1].std() > 5, 'a blank tele picture'
    assert f.attrs['route'].decode() == e['route']
    assert f['measurements/command'].dtype == np.int8
    r = f['measurements/radar'][:]  # 9 sectors x (range m, closing m/s)
    assert r.shape == (T, 9, 2) and r.dtype == np.float32 and (r[:, :, 0] > 0).all() and (r[:, :, 0] <= 60).all()
    assert (r[:, :, 1][r[:, :, 0] == 60] == 0).all(), 'a closing speed without a return'
    g = h5py.File(sys.argv[2] + '/' + e['file'], 'r')
    for k in ['camera/front', 'camera/tele', 'bev', 'teacher/controls', 'teacher/waypoints',
              'measurements/target_point', 'measurements/radar']:
        assert np.array_equal(f[k][:], g[k][:]), k + ' differs between 2 workers and 1'
print('ok')
)";
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + dir.string() + " " + one.string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[512];
  std::string out;
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  EXPECT_EQ(pclose(pipe), 0) << out;
  EXPECT_EQ(out, "ok\n");
  // an existing dataset is never overwritten
  const auto again = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + dir.string());
  EXPECT_EQ(again.code, 2) << again.out;
}

// --repetitions: ROUTE_rep{k}.h5 with eval's seeds (route seed + k); --conditions cycled in episode order
TEST(Collect, RepetitionsAndConditionsAreEpisodesOfTheirOwn) {
  const ScratchDir dir("collect_reps");
  const std::string smoke = Source("scenarios/smoke.yaml");
  const auto one = RunCli("collect --suite " + smoke + " --out " + (dir / "one").string() + " --max-steps 60 --jobs 2");
  ASSERT_EQ(one.code, 0) << one.out;
  const auto reps = RunCli("collect --suite " + smoke + " --out " + (dir / "reps").string() +
                           " --max-steps 60 --jobs 2 --repetitions 2 --conditions clear_noon,night");
  ASSERT_EQ(reps.code, 0) << reps.out;
  // a progress line an episode: done/total, frames, elapsed, ETA
  EXPECT_NE(reps.out.find("[6/6] "), std::string::npos) << reps.out;
  EXPECT_NE(reps.out.find("elapsed, ETA "), std::string::npos) << reps.out;
  const auto [ok, out] = Python(dir, R"(import json, sys, h5py, numpy as np
d = sys.argv[1]
m = json.load(open(d + '/reps/manifest.json'))
assert m['episodes_count'] == 6 and m['frames'] == 360, m
assert m['config']['repetitions'] == 2 and m['config']['conditions'] == ['clear_noon', 'night'], m['config']
assert m['config']['noise'] == 0 and m['config']['max_steps'] == 60, m['config']
seeds = {'grid_left': 1, 'suburb_left_priority': 2, 'highway_merge': 3}
other_traffic = 0
assert [(e['route'], e['repetition']) for e in m['episodes']] == [(r, k) for r in seeds for k in (0, 1)], m
for i, e in enumerate(m['episodes']):
    r, k = e['route'], e['repetition']
    assert e['file'] == '%s_rep%d.h5' % (r, k), e
    assert e['seed'] == seeds[r] + k, e
    assert e['condition'] == ['clear_noon', 'night'][i % 2], e
    f = h5py.File(d + '/reps/' + e['file'], 'r')
    assert f.attrs['seed'] == seeds[r] + k and f.attrs['repetition'] == k
    assert f.attrs['condition'].decode() == e['condition']
    assert json.loads(f.attrs['config'].decode()) == m['config']
    assert f['noise'].dtype == np.int8 and f['noise'].shape == (60,) and not f['noise'][:].any()
    one = h5py.File(d + '/one/%s_rep0.h5' % r, 'r')
    keys = ['camera/front', 'bev', 'teacher/controls', 'measurements/speed']
    same = [np.array_equal(f[k2][:], one[k2][:]) for k2 in keys]
    if k == 0:
        assert all(same), (r, 'rep0 is the one-repetition episode')
    else:
        assert not same[0], (r, 'night on the camera')
        other_traffic += not same[1]  # another seed: other traffic, where the BEV sees it within 3 s
assert other_traffic > 0, 'every repetition drove in the same traffic'
print('ok')
)",
                                dir.string());
  EXPECT_TRUE(ok) << out;
  EXPECT_EQ(out, "ok\n");
}

// --noise: perturbed execution, the teacher's labels; the same arguments give the same bytes
TEST(Collect, NoiseInjectionPerturbsTheCarNotTheLabels) {
  const ScratchDir dir("collect_noise");
  const std::string base = "collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 100 --jobs 2 --out ";
  for (const auto& [name, args] : std::vector<std::pair<std::string, std::string>>{
           {"plain", ""}, {"zero", " --noise 0"}, {"noisy", " --noise 1"}, {"again", " --noise 1"}}) {
    const auto r = RunCli(base + (dir / name).string() + args);
    ASSERT_EQ(r.code, 0) << name << "\n" << r.out;
  }
  for (const char* episode : {"grid_left_rep0.h5", "suburb_left_priority_rep0.h5", "highway_merge_rep0.h5"}) {
    // determinism: bit for bit; --noise 0 is no noise at all
    EXPECT_EQ(Bytes(dir / "noisy" / episode), Bytes(dir / "again" / episode)) << episode;
    EXPECT_EQ(Bytes(dir / "plain" / episode), Bytes(dir / "zero" / episode)) << episode;
  }
  EXPECT_EQ(Bytes(dir / "noisy" / "manifest.json"), Bytes(dir / "again" / "manifest.json"));
  const auto [ok, out] = Python(dir, R"(import json, sys, h5py, numpy as np
d = sys.argv[1]
m = json.load(open(d + '/noisy/manifest.json'))
assert m['config']['noise'] == 1 and m['noise_frames'] > 0, m
labels = ['teacher/controls', 'teacher/waypoints', 'teacher/reason']
seen = 0
for e in m['episodes']:
    clean, noisy = h5py.File(d + '/plain/' + e['file'], 'r'), h5py.File(d + '/noisy/' + e['file'], 'r')
    assert not clean['noise'][:].any()
    z = noisy['noise'][:]
    assert z.dtype == np.int8 and set(np.unique(z)) <= {0, 1} and int(z.sum()) == e['noise_frames'], e
    speed = noisy['measurements/speed'][:]
    assert (speed[z == 1] > 2.0).all(), 'perturbed only above 2 m/s'
    if not z.any():
        continue
    seen += 1
    f = int(np.argmax(z))
    # up to and including the first perturbed step the state is the clean run's, so are the labels:
    # they are the teacher's from that state, not the executed (perturbed) controls
    for k in labels + ['measurements/speed', 'measurements/target_point', 'camera/front']:
        assert np.array_equal(clean[k][:f + 1], noisy[k][:f + 1]), (e['file'], k, f)
    # after it the car went elsewhere: what it sees differs
    later = slice(f + 1, None)
    assert not np.array_equal(clean['measurements/target_point'][later], noisy['measurements/target_point'][later]), e
    c = noisy['teacher/controls'][:]
    assert (c[:, 0] >= -1).all() and (c[:, 0] <= 1).all() and (c[:, 1:] >= 0).all() and (c[:, 1:] <= 1).all()
assert seen > 0, 'no episode was perturbed'
print('ok')
)",
                                dir.string());
  EXPECT_TRUE(ok) << out;
  EXPECT_EQ(out, "ok\n");
}

// what the simulation said of the events at the episode's end, seen by an observer of the episode
struct EventsAtEnd : agents::StepObserver {
  std::vector<sim::PlannedEvent> planned;
  std::vector<sim::EventStatus> status;
  void OnStep(const agents::StepContext&) override {}
  void OnEnd(const agents::EpisodeEnd& end) override {
    planned = end.model.events;
    status = end.state.events;
  }
};

// issue 22: an episode records its teacher's style (drawn from its seed) and, per event, the way the ego
// took (for analysis, never a student input); the project's reader and h5py read them back
TEST(Collect, EpisodesRecordTheTeachersStyleAndTheModeAtEachEvent) {
  const ScratchDir dir("collect_modes");
  // a choice point (a parked car on the middle of three lanes) on a styled route; a plain route beside it
  const fs::path suite_file = dir / "modes.yaml";
  std::ofstream(suite_file) << R"(suite: modes
routes:
  - {id: either, map: highway, start: {edge: EB1}, end: {edge: EB3}, traffic: empty, pedestrians: none, seed: 7,
     teacher_style: random, events: [{type: ParkedObstacle, at: 520, side: either}]}
  - {id: plain, map: grid, start: {edge: A0B0}, end: {edge: B0C0}, traffic: empty, pedestrians: none, seed: 3}
)";
  const io::Suite suite = io::LoadSuite(suite_file.string());
  CollectConfig config;
  config.suite_file = suite_file.string();
  config.max_steps = 600;  // 30 s: past the parked car at 520 m
  // the teacher stops behind the car; a driver that holds straight on meets it
  config.driver = "scripted:0,0.7,0@60";
  config.beta = 0.0;
  EventsAtEnd either, plain;
  CollectEpisode(suite, 0, 0, (dir / "either_rep0.h5").string(), config, {&either});
  config.max_steps = 20;
  CollectEpisode(suite, 1, 0, (dir / "plain_rep0.h5").string(), config, {&plain});

  ASSERT_EQ(either.planned.size(), 1u);
  ASSERT_EQ(either.status.size(), 1u);
  const sim::EventStatus& st = either.status[0];
  EXPECT_TRUE(either.planned[0].choice);
  // the drive exercises what is recorded: it passed the car's middle (a mode) and hit it
  EXPECT_FALSE(st.mode.empty()) << "the scripted drive no longer reaches the parked car: give it another";
  EXPECT_TRUE(st.collided);

  const EpisodeMeta m = ReadEpisodeMeta((dir / "either_rep0.h5").string());
  EXPECT_EQ(m.route, "either");
  EXPECT_EQ(m.seed, 7u);
  sim::WorldModel styled;  // the episode's style: drawn from its seed and its route's id
  styled.route.id = "either";
  styled.route.teacher_style = "random";
  styled.traffic.seed = 7;
  EXPECT_EQ(m.teacher_style, planner::StyleName(planner::EpisodeStyle(styled)));
  EXPECT_EQ(m.teacher_style.rfind("side=", 0), 0u) << m.teacher_style;
  EXPECT_EQ(m.events_json,
            "[{\"type\": \"ParkedObstacle\", \"at_m\": 520.00, \"choice\": true, \"mode\": \"" + st.mode +
                "\", \"collided\": true, \"outcome\": \"" + st.outcome + "\"}]");
  EXPECT_EQ(m.camera_width, 256);
  EXPECT_EQ(m.bev_channels, 13);
  const EpisodeMeta p = ReadEpisodeMeta((dir / "plain_rep0.h5").string());
  EXPECT_EQ(p.teacher_style, "");  // a route without a style
  EXPECT_EQ(p.events_json, "[]");

  // h5py reads them: the style as text, the events as a JSON list of the documented keys
  const auto [ok, out] = Python(dir, R"(import json, sys, h5py
d = sys.argv[1]
f = h5py.File(d + '/either_rep0.h5', 'r')
style = f.attrs['teacher_style'].decode()
assert style.startswith('side=') and ',gap=' in style and ',cruise=' in style, style
events = json.loads(f.attrs['events'].decode())
assert len(events) == 1, events
e = events[0]
assert sorted(e) == ['at_m', 'choice', 'collided', 'mode', 'outcome', 'type'], e
assert e['type'] == 'ParkedObstacle' and e['at_m'] == 520.0 and e['choice'] is True, e
assert e['mode'] in ('left', 'right', 'through') and e['collided'] is True and isinstance(e['outcome'], str), e
g = h5py.File(d + '/plain_rep0.h5', 'r')
assert g.attrs['teacher_style'].decode() == '' and json.loads(g.attrs['events'].decode()) == []
print('ok')
)",
                                dir.string());
  EXPECT_TRUE(ok) << out;
  EXPECT_EQ(out, "ok\n");
}

// a file written before the attributes (here by h5py, its text attributes variable-length) still reads
TEST(EpisodeWriter, ReadsMetaOfFilesWithoutTheNewerAttributes) {
  const ScratchDir dir("episode_old");
  const auto [ok, out] = Python(dir, R"(import sys, h5py
f = h5py.File(sys.argv[1] + '/old.h5', 'w')
f.attrs['format'] = 'roadschool episode 1'
f.attrs['route'] = 'grid_left'
f.attrs['seed'] = 5.0
f.create_dataset('camera/front', (3, 144, 256, 3), dtype='uint8')
f.close()
h5py.File(sys.argv[1] + '/other.h5', 'w').close()
print('ok')
)",
                                dir.string());
  ASSERT_TRUE(ok) << out;
  const EpisodeMeta m = ReadEpisodeMeta((dir / "old.h5").string());
  EXPECT_EQ(m.route, "grid_left");
  EXPECT_EQ(m.seed, 5u);
  EXPECT_EQ(m.camera_height, 144);
  EXPECT_EQ(m.tele_width, 0);  // none recorded
  EXPECT_EQ(m.teacher_style, "");
  EXPECT_EQ(m.events_json, "");
  // not an episode: one line naming the file
  for (const char* name : {"other.h5", "check.py"}) {
    try {
      ReadEpisodeMeta((dir / name).string());
      ADD_FAILURE() << name << " was read as an episode";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string()), std::string::npos) << e.what();
    }
  }
}

TEST(EpisodeWriter, LeavesNothingWhenNotClosed) {
  const ScratchDir scratch("episode");
  const fs::path dir = scratch / "episodes";  // the writer makes its folder
  EpisodeMeta m;
  m.camera_width = 4, m.camera_height = 2, m.bev_channels = 1, m.bev_height = 2, m.bev_width = 2;
  const std::vector<uint8_t> cam(4 * 2 * 3, 7), bev(4, 1);
  const std::vector<float> wp(16, 0.5f);
  {
    EpisodeWriter w((dir / "a.h5").string(), m);
    Sample s;
    s.camera = cam.data(), s.bev = bev.data(), s.waypoints = wp.data();
    w.Append(s);
    EXPECT_EQ(w.steps(), 1);
  }
  EXPECT_FALSE(fs::exists(dir / "a.h5"));
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_THROW(EpisodeWriter("/proc/no/such/dir/x.h5", m), std::exception);
}

}  // namespace
}  // namespace roadschool::learn
