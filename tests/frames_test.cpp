#include "massx/frames.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

using namespace massx;

TEST(frames, rotations_are_proper_and_orthonormal) {
    for (Frame f : {Frame::paper, Frame::rsw, Frame::lvlh}) {
        const Mat3 r = frame_to_paper(f);
        EXPECT_LE((r * r.transpose() - Mat3::Identity()).norm(), 0.0);
        EXPECT_EQ(r.determinant(), 1.0);
    }
}

TEST(frames, axes_mean_what_the_names_say) {
    // paper: x along-track, y orbit normal, z radial out.
    const Vec3 along(1, 0, 0), normal(0, 1, 0), radial(0, 0, 1);
    EXPECT_EQ(to_paper(Vec3(1, 0, 0), Frame::rsw), radial);
    EXPECT_EQ(to_paper(Vec3(0, 1, 0), Frame::rsw), along);
    EXPECT_EQ(to_paper(Vec3(0, 0, 1), Frame::rsw), normal);
    EXPECT_EQ(to_paper(Vec3(1, 0, 0), Frame::lvlh), along);
    EXPECT_EQ(to_paper(Vec3(0, 1, 0), Frame::lvlh), -normal);
    EXPECT_EQ(to_paper(Vec3(0, 0, 1), Frame::lvlh), -radial); // towards Earth
}

TEST(frames, names_round_trip) {
    for (Frame f : {Frame::paper, Frame::rsw, Frame::lvlh})
        EXPECT_EQ(parse_frame(frame_name(f)), f);
    EXPECT_EQ(parse_frame("qsw"), Frame::rsw);
    EXPECT_FALSE(parse_frame("LVLH").has_value());
}

TEST(frames, round_trips_and_cw_equations_in_rsw) {
    std::mt19937 rng(test::seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const double w = 0.0011;
    for (int i = 0; i < 1000; ++i) {
        State s;
        for (int k = 0; k < 6; ++k) s[k] = 100.0 * uni(rng);
        for (Frame f : {Frame::paper, Frame::rsw, Frame::lvlh})
            EXPECT_LE((to_paper(from_paper(s, f), f) - s).norm(), 1e-13);
        // In RSW the CW equations read ẍ − 2ωẏ − 3ω²x = 0, ÿ + 2ωẋ = 0, z̈ + ω²z = 0 (Hill).
        const State q = from_paper(s, Frame::rsw);
        const State acc_paper = system_matrix(w) * s;
        const Vec3 a = from_paper(Vec3(acc_paper.tail<3>()), Frame::rsw);
        EXPECT_NEAR(a[0], 2 * w * q[4] + 3 * w * w * q[0], 1e-12);
        EXPECT_NEAR(a[1], -2 * w * q[3], 1e-12);
        EXPECT_NEAR(a[2], -w * w * q[2], 1e-12);
    }
}
