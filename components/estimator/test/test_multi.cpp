#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <numbers>
#include <random>

using namespace tipflow::estimator;
namespace syn = tipflow::estimator::synthetic;

namespace {

const Eigen::Vector3d kFist{0.0, 0.0, 0.03};

// Frames of several candidates: the points given are projected with noise and
// shuffled into random ranks among `extra` uniform outliers.
std::vector<Observation> mixed_sequence(const std::vector<Eigen::Vector3d>& points, int extra,
                                        unsigned seed, std::vector<int>* tip_rank) {
    const Camera cam = syn::camera();
    std::mt19937 rng(seed);
    std::vector<Observation> obs;
    for (const Eigen::Isometry3d& T : syn::turning_hand_poses(200, seed, points.front())) {
        std::vector<std::pair<int, Candidate>> c;
        for (std::size_t p = 0; p < points.size(); ++p) {
            c.push_back({int(p), syn::noisy_projection(cam, T, points[p], 2.0, rng)});
        }
        for (int k = 0; k < extra; ++k) c.push_back({-1, syn::uniform_outlier(cam, rng)});
        std::shuffle(c.begin(), c.end(), rng);
        Observation o{T, {}};
        for (std::size_t k = 0; k < c.size(); ++k) {
            o.candidates.push_back(c[k].second);
            if (c[k].first == 0 && tip_rank != nullptr) tip_rank->push_back(int(k));
        }
        obs.push_back(o);
    }
    return obs;
}

}  // namespace

TEST_CASE("the tip is found when it is the 2nd or 3rd candidate", "[estimator][multi]") {
    const Camera cam = syn::camera();
    std::mt19937 rng(5);
    std::vector<Observation> obs;
    std::vector<int> rank;
    for (const Eigen::Isometry3d& T : syn::turning_hand_poses(200, 51u, syn::kTip)) {
        Observation o{T, {syn::uniform_outlier(cam, rng), syn::uniform_outlier(cam, rng)}};
        const int r = 1 + int(rng() % 2);
        o.candidates.insert(o.candidates.begin() + r, syn::noisy_projection(cam, T, syn::kTip, 2.0, rng));
        rank.push_back(r);
        obs.push_back(o);
    }
    const Estimate e = estimate_tip(cam, obs);
    CHECK((e.tip_hand - syn::kTip).norm() < 0.005);
    int right = 0;
    for (std::size_t i = 0; i < obs.size(); ++i) right += e.chosen_candidate[i] == rank[i];
    CHECK(right >= 195);
}

TEST_CASE("a fist as well supported as the tip loses to the distal tip", "[estimator][multi]") {
    std::vector<int> rank;
    const auto obs = mixed_sequence({syn::kTip, kFist}, 0, 61u, &rank);
    const Estimate e = estimate_tip(syn::camera(), obs);
    CHECK((e.tip_hand - syn::kTip).norm() < 0.005);
    REQUIRE_FALSE(e.warnings.empty());
    CHECK_THAT(e.warnings.front(), Catch::Contains("distal"));
    const auto fist = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                   [](const Alternative& a) { return (a.tip_hand - kFist).norm() < 0.01; });
    REQUIRE(fist != e.alternatives.end());
    CHECK(fist->well_supported);
    CHECK_FALSE(fist->chosen);
    CHECK(fist->support > 150);
    const int chosen = int(std::count_if(e.alternatives.begin(), e.alternatives.end(),
                                         [](const Alternative& a) { return a.chosen; }));
    CHECK(chosen == 1);
    for (std::size_t i = 0; i < obs.size(); ++i) CHECK(e.chosen_candidate[i] == rank[i]);
}

TEST_CASE("a fist inside the body prior is no candidate at all", "[estimator][multi]") {
    const auto obs = mixed_sequence({syn::kTip, kFist}, 1, 62u, nullptr);
    Config cfg;
    cfg.body = {BodyVolume::sphere(Eigen::Vector3d::Zero(), 0.045),
                BodyVolume::capsule({-0.06, 0, 0}, {-0.31, 0, 0}, 0.04)};
    const Estimate e = estimate_tip(syn::camera(), obs, cfg);
    CHECK((e.tip_hand - syn::kTip).norm() < 0.005);
    for (const Alternative& a : e.alternatives) {
        if (!a.chosen) CHECK_FALSE(a.well_supported);
    }
    CHECK_FALSE(e.on_prior_boundary);
}

TEST_CASE("an optimum pushed onto the prior's edge is flagged", "[estimator][multi]") {
    const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.1, 71u);
    Config cfg;
    cfg.body = {BodyVolume::box(syn::kTip, Eigen::Vector3d(0.01, 0.01, 0.01))};
    const Estimate e = estimate_tip(syn::camera(), obs, cfg);
    CHECK(e.on_prior_boundary);
    CHECK_THAT(e.warnings.front(), Catch::Contains("boundary"));
    CHECK((e.tip_hand - syn::kTip).cwiseAbs().maxCoeff() > 0.0099);

    Config near;
    near.max_distance_from_hand = 0.24;
    const Estimate f = estimate_tip(syn::camera(), obs, near);
    CHECK(f.on_prior_boundary);
    CHECK(f.tip_hand.norm() < 0.2401);
}

TEST_CASE("a more distal optimum at the image's edge loses to the tip in view", "[estimator][multi]") {
    // Something the frame cuts off (the forearm leaving the image) moves with
    // the hand and can lie farther from it than the tip. Find a point 30 cm
    // from the tip, more distal, that projects beyond the right or bottom of
    // every view of the tip in many frames, then crop the image there.
    const Camera full = syn::camera();
    const auto poses = syn::turning_hand_poses(200, 71u, syn::kTip);
    std::mt19937 zero(1);
    double tip_right = 0, tip_bottom = 0;
    for (const auto& T : poses) {
        const Candidate c = syn::noisy_projection(full, T, syn::kTip, 0.0, zero);
        tip_right = std::max(tip_right, c.u);
        tip_bottom = std::max(tip_bottom, c.v);
    }
    const std::vector<Eigen::Vector3d> directions{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0),
                                                  Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0),
                                                  Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 0).normalized(),
                                                  Eigen::Vector3d(-1, 1, 0).normalized(),
                                                  Eigen::Vector3d(1, -1, 0).normalized(),
                                                  Eigen::Vector3d(-1, -1, 0).normalized()};
    // For each direction, the edge that leaves the point beyond it in a
    // quarter of the frames (the 75th percentile of its u or v).
    Eigen::Vector3d arm = Eigen::Vector3d::Zero();
    double best = -1e9, edge = 0;
    bool crop_width = true;
    for (const Eigen::Vector3d& d : directions) {
        const Eigen::Vector3d p = syn::kTip + 0.3 * d;
        if (p.norm() <= syn::kTip.norm() + 0.03) continue;
        std::vector<double> us, vs;
        for (const auto& T : poses) {
            const Candidate c = syn::noisy_projection(full, T, p, 0.0, zero);
            us.push_back(c.u);
            vs.push_back(c.v);
        }
        std::sort(us.begin(), us.end());
        std::sort(vs.begin(), vs.end());
        const double u75 = us[us.size() * 3 / 4], v75 = vs[vs.size() * 3 / 4];
        if (u75 - tip_right > best) best = u75 - tip_right, arm = p, crop_width = true, edge = u75;
        if (v75 - tip_bottom > best) best = v75 - tip_bottom, arm = p, crop_width = false, edge = v75;
    }
    CAPTURE(arm.transpose(), best);
    // The tip stays 5 % of the image plus 10 px inside the cropped edge in every frame.
    REQUIRE(best > 0.05 * full.height + 10);
    const auto obs = mixed_sequence({syn::kTip, arm}, 0, 71u, nullptr);
    Camera cropped = full;
    if (crop_width) cropped.width = static_cast<int>(edge);
    else cropped.height = static_cast<int>(edge);
    const Estimate e = estimate_tip(cropped, obs);
    CAPTURE(cropped.width, cropped.height, e.tip_hand.transpose());
    CHECK((e.tip_hand - syn::kTip).norm() < 0.005);
    const auto a = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                [&](const Alternative& x) { return (x.tip_hand - arm).norm() < 0.01; });
    REQUIRE(a != e.alternatives.end());
    CHECK(a->well_supported);
    CHECK(a->in_view < 0.9);
    CHECK_FALSE(a->chosen);
    const bool said = std::any_of(e.warnings.begin(), e.warnings.end(),
                                  [](const std::string& w) { return w.find("image's edge") != std::string::npos; });
    CHECK(said);
}

TEST_CASE("between two estimates, the one in view beats a more distal one at the image's edge", "[estimator][multi]") {
    Estimate near, far;
    near.tip_hand = Eigen::Vector3d(0, 0, 0.12);
    far.tip_hand = Eigen::Vector3d(-0.19, 0, 0.03);
    CHECK(clearly_more_distal(far, near));  // both in view: the paper's rule
    far.in_view = 0.8;                      // the forearm leaving the frame
    CHECK_FALSE(clearly_more_distal(far, near));
    CHECK(clearly_more_distal(near, far));  // in view wins although nearer the hand
    near.in_view = 0.5;                     // neither in view: distance again
    CHECK(clearly_more_distal(far, near));
    CHECK_FALSE(clearly_more_distal(near, far));
}

TEST_CASE("a second estimate only deeper along the first's lines of sight is the same place, not a farther end", "[estimator][multi]") {
    // Cameras 0.5 m from the tool end, spread +-15 deg about +x of {H}.
    const Eigen::Vector3d tip(0.1, 0.17, 0.0);
    std::vector<Eigen::Isometry3d> poses;
    for (int k = -3; k <= 3; ++k) {
        const double a = 5.0 * k * M_PI / 180;
        const Eigen::Vector3d centre = tip + 0.5 * Eigen::Vector3d(std::cos(a), 0, std::sin(a));
        Eigen::Isometry3d T_hand_cam = Eigen::Isometry3d::Identity();
        T_hand_cam.translation() = centre;
        poses.push_back(T_hand_cam.inverse());  // only the camera centre is read
    }
    double angle = -1;
    // 62 mm behind, 9 deg from the mean line of sight: only deeper.
    const Eigen::Vector3d deeper = tip - 0.062 * Eigen::Vector3d(std::cos(0.157), std::sin(0.157), 0);
    CHECK(only_deeper_along_sight(poses, deeper, tip, &angle));
    CHECK(angle == Approx(9.0).margin(0.1));
    // As far, but out along a tool across the lines of sight: a farther end.
    CHECK_FALSE(only_deeper_along_sight(poses, tip + Eigen::Vector3d(0, 0.062, 0), tip, &angle));
    CHECK(angle == Approx(90.0).margin(0.1));
    // Along the line of sight but within a tool end's width: maybe that end.
    CHECK_FALSE(only_deeper_along_sight(poses, tip - Eigen::Vector3d(0.036, 0, 0), tip));
    // Just outside the angle.
    const double b = (kAlongSightDeg + 1.0) * M_PI / 180;
    CHECK_FALSE(only_deeper_along_sight(poses, tip - 0.07 * Eigen::Vector3d(std::cos(b), std::sin(b), 0), tip));
}

TEST_CASE("a second estimate replaces the first only when it lies farther out along the same tool", "[estimator][multi]") {
    Estimate handle, blade, forearm, fist;
    handle.tip_hand = Eigen::Vector3d(-0.011, 0.003, 0.068);  // the voter on a screwdriver's handle
    blade.tip_hand = Eigen::Vector3d(-0.01, 0.0, 0.20);       // edge-max at its blade's end, 10 deg off
    forearm.tip_hand = Eigen::Vector3d(-0.185, -0.019, 0.041); // edge-max on a forearm drawn rigid with the hand
    fist.tip_hand = Eigen::Vector3d(0.01, 0.0, 0.01);         // no direction to compare
    CHECK(farther_along_same_tool(blade, handle));
    CHECK(clearly_more_distal(forearm, handle));               // farther from the hand, so the paper's rule alone takes it
    CHECK_FALSE(farther_along_same_tool(forearm, handle));     // but 69 deg away from it
    CHECK_FALSE(farther_along_same_tool(handle, blade));       // nearer the hand
    CHECK(farther_along_same_tool(forearm, fist));             // from the hand itself only the distance counts
    Estimate tilted;  // just inside the angle: 25 deg from the handle's direction, farther out
    tilted.tip_hand = 0.2 * Eigen::Vector3d(std::sin(25.0 * M_PI / 180), 0, std::cos(25.0 * M_PI / 180));
    Estimate straight;
    straight.tip_hand = Eigen::Vector3d(0, 0, 0.07);
    CHECK(farther_along_same_tool(tilted, straight));
    tilted.tip_hand = 0.2 * Eigen::Vector3d(std::sin(35.0 * M_PI / 180), 0, std::cos(35.0 * M_PI / 180));
    CHECK_FALSE(farther_along_same_tool(tilted, straight));
    // In view against one at the image's edge: the in-view rule alone, whatever the angle.
    Estimate edge = forearm;
    edge.in_view = 0.5;  // the first estimate on the forearm leaving the frame
    Estimate side;       // the tip, in view, nearer the hand and 70 deg away from it
    side.tip_hand = Eigen::Vector3d(0.0, 0.03, 0.12);
    CHECK(farther_along_same_tool(side, edge));
    CHECK_FALSE(farther_along_same_tool(edge, side));
}

namespace {

// `always` in every frame; `second` in a share `second_share` of them, as the
// first or the second candidate by turns. The hand turns about syn::kTip.
std::vector<Observation> one_always_one_partly(const Eigen::Vector3d& always, const Eigen::Vector3d& second,
                                               double second_share, unsigned seed) {
    const Camera cam = syn::camera();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Observation> obs;
    int i = 0;
    for (const Eigen::Isometry3d& T : syn::turning_hand_poses(200, seed, syn::kTip)) {
        Observation o{T, {syn::noisy_projection(cam, T, always, 2.0, rng), syn::uniform_outlier(cam, rng)}};
        if (u01(rng) < second_share) {
            const Candidate c = syn::noisy_projection(cam, T, second, 2.0, rng);
            o.candidates.insert(o.candidates.begin() + (i++ % 2), c);
        }
        obs.push_back(o);
    }
    return obs;
}

}  // namespace

TEST_CASE("optima a few millimetres apart are told apart by the posterior, not by their distance from the hand",
          "[estimator][multi]") {
    // A point 25 mm beside the tip (across the line of sight, y_H) and 11 mm
    // farther from the hand, seen in 60 %
    // of the frames: well supported (over half the tip's support), but within
    // the distal margin of the tip, at well under 0.75 of its posterior.
    const Eigen::Vector3d beside = syn::kTip + Eigen::Vector3d(0.0, 0.025, 0.010);
    REQUIRE(beside.norm() > syn::kTip.norm() + 0.005);
    REQUIRE(beside.norm() < syn::kTip.norm() + Config{}.distal_margin);
    const auto obs = one_always_one_partly(syn::kTip, beside, 0.6, 71u);
    // A start at the second point, as a previous estimate would be: the
    // search's own seeds are 20 mm apart (seed_separation).
    const Estimate e = estimate_tip(syn::camera(), obs, Config{}, {beside});
    CHECK((e.tip_hand - syn::kTip).norm() < 0.004);
    const auto other = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                    [&](const Alternative& a) { return (a.tip_hand - beside).norm() < 0.004; });
    REQUIRE(other != e.alternatives.end());
    CHECK(other->well_supported);
    CHECK_FALSE(other->chosen);
    CHECK(other->outweighed);
    const auto chosen = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                     [](const Alternative& a) { return a.chosen; });
    REQUIRE(chosen != e.alternatives.end());
    CHECK(other->log_posterior < Config{}.distal_posterior_ratio * chosen->log_posterior);
    REQUIRE_FALSE(e.warnings.empty());
    CHECK_THAT(e.warnings.front(), Catch::Contains("mm farther from the hand, but a far more probable optimum"));

    SECTION("with no margin, the paper's rule alone takes the farther point") {
        Config c;
        c.distal_margin = 0.0;
        CHECK((estimate_tip(syn::camera(), obs, c, {beside}).tip_hand - beside).norm() < 0.004);
    }
    SECTION("a ratio out of [0, 1] is refused") {
        Config c;
        c.distal_posterior_ratio = 1.5;
        CHECK_THROWS_WITH(estimate_tip(syn::camera(), obs, c), Catch::Contains("distal_posterior_ratio"));
    }
}

TEST_CASE("beyond the distal margin the farther well-supported optimum wins though less probable",
          "[estimator][multi]") {
    // The tip seen in 60 % of the frames, and a label 40 mm nearer the hand
    // along the tool seen in all of them: the paper's most distal part wins.
    const Eigen::Vector3d label = syn::kTip * ((syn::kTip.norm() - 0.04) / syn::kTip.norm());
    const auto obs = one_always_one_partly(label, syn::kTip, 0.6, 72u);
    const Estimate e = estimate_tip(syn::camera(), obs, Config{}, {syn::kTip});
    const auto near = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                   [&](const Alternative& a) { return (a.tip_hand - label).norm() < 0.004; });
    REQUIRE(near != e.alternatives.end());
    CHECK(near->well_supported);
    CHECK_FALSE(near->chosen);
    CHECK((e.tip_hand - syn::kTip).norm() < 0.004);
    const auto chosen = std::find_if(e.alternatives.begin(), e.alternatives.end(),
                                     [](const Alternative& a) { return a.chosen; });
    REQUIRE(chosen != e.alternatives.end());
    CHECK(chosen->log_posterior < near->log_posterior);
    REQUIRE_FALSE(e.warnings.empty());
    CHECK_THAT(e.warnings.front(), Catch::Contains("chose the more distal"));
}

TEST_CASE("an optimum explained by a better-supported one's own detections is out of the distal race",
          "[estimator][multi]") {
    // The tip seen from all round in 100 frames, and from 120 more whose
    // cameras all lie on one line through it (at 0.35-0.65 m, turned about
    // that line): in those, every point of the line projects where the tip
    // does. A point 0.1 m beyond the tip along the line explains those 120
    // frames, by the very candidates that the tip explains: well supported
    // and the more distal, but no other thing, only the tip's depth where
    // these views do not fix it (the shared sample reversed: edge-max's first
    // estimate, 0.1 m out along the first frames' line of sight). The
    // frames from all round keep that point in view, as it was there: the
    // rule is then what keeps it from being chosen.
    const Camera cam = syn::camera();
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const Eigen::Vector3d along = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
    const Eigen::Vector3d beyond = syn::kTip + 0.1 * along;
    std::vector<Observation> obs;
    for (const Eigen::Isometry3d& T : syn::turning_hand_poses(100, 23u, beyond))
        obs.push_back({T, {syn::noisy_projection(cam, T, syn::kTip, 1.0, rng), syn::uniform_outlier(cam, rng)}});
    const Eigen::Vector3d side = along.cross(Eigen::Vector3d::UnitX()).normalized();
    for (int i = 0; i < 120; ++i) {
        const double turn = 2.0 * std::numbers::pi * u01(rng), s = 0.35 + 0.3 * u01(rng);
        const Eigen::Vector3d x = Eigen::AngleAxisd(turn, along) * side, y = along.cross(x);
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear().row(0) = x.transpose();
        T.linear().row(1) = y.transpose();
        T.linear().row(2) = along.transpose();
        T.translation() = -T.linear() * (syn::kTip - s * along);  // the camera s behind the tip, looking along the line
        REQUIRE((predict(cam, T, beyond) - predict(cam, T, syn::kTip)).norm() < 1e-6);
        obs.push_back({T, {syn::noisy_projection(cam, T, syn::kTip, 1.0, rng), syn::uniform_outlier(cam, rng)}});
    }
    const Estimate e = estimate_tip(cam, obs, Config{}, {beyond});
    CHECK((e.tip_hand - syn::kTip).norm() < 0.003);
    const auto far = std::find_if(e.alternatives.begin(), e.alternatives.end(), [&](const Alternative& a) {
        return a.distance_from_hand > syn::kTip.norm() + 0.05;
    });
    REQUIRE(far != e.alternatives.end());
    INFO("support " << far->support << " in view " << far->in_view << " at " << far->tip_hand.transpose());
    CHECK(far->well_supported);
    CHECK(far->shadowed);
    CHECK_FALSE(far->outweighed);  // the distal margin's rule does not reach it
    CHECK(std::any_of(e.warnings.begin(), e.warnings.end(),
                      [](const std::string& w) { return w.find("by the same candidates") != std::string::npos; }));

    SECTION("without the rule, the paper's most distal well-supported optimum is that point, which no view fixes") {
        Config c;
        c.shared_detections = 1.5;
        CHECK_THROWS_WITH(estimate_tip(cam, obs, c, {beyond}), Catch::Contains("viewpoint change"));
    }
    SECTION("a share that is not positive is refused") {
        Config c;
        c.shared_detections = 0.0;
        CHECK_THROWS_WITH(estimate_tip(cam, obs, c), Catch::Contains("shared_detections"));
    }
}
