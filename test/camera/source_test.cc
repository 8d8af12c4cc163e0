// parse_source: which kind of source a --left/--right text names, and the errors for texts that
// name none.
#include <gtest/gtest.h>

#include "shoal/camera/source.h"

namespace shoal::camera {
namespace {

TEST(CameraSource, ADevicePathIsADevice) {
  const SourceSpec s = parse_source("/dev/video0");
  EXPECT_EQ(s.kind, SourceKind::kDevice);
  EXPECT_EQ(s.path, "/dev/video0");
  EXPECT_EQ(parse_source("/dev/v4l/by-id/usb-cam-video-index0").kind, SourceKind::kDevice);
}

TEST(CameraSource, AnIntegerIsTheDeviceOfThatIndex) {
  const SourceSpec s = parse_source("2");
  EXPECT_EQ(s.kind, SourceKind::kIndex);
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.path, "/dev/video2");
  EXPECT_EQ(s.text, "2");
  EXPECT_THROW(parse_source("1024"), CameraError);
  EXPECT_THROW(parse_source("00000001"), CameraError);
}

TEST(CameraSource, APrintfPatternIsAnImageSequence) {
  const SourceSpec s = parse_source("rec/left_%04d.png");
  EXPECT_EQ(s.kind, SourceKind::kPattern);
  EXPECT_EQ(sequence_file(s, 7), "rec/left_0007.png");
  EXPECT_EQ(sequence_file(parse_source("f%d.pgm"), 12), "f12.pgm");
  // A literal percent sign is not a conversion.
  const SourceSpec pct = parse_source("100%%_%03d.png");
  EXPECT_EQ(pct.kind, SourceKind::kPattern);
  EXPECT_EQ(sequence_file(pct, 5), "100%_005.png");
}

TEST(CameraSource, AnyOtherNameIsAVideoFile) {
  EXPECT_EQ(parse_source("left.mp4").kind, SourceKind::kFile);
  EXPECT_EQ(parse_source("/tmp/run 3/left.avi").kind, SourceKind::kFile);
  EXPECT_EQ(parse_source("100%%.mp4").kind, SourceKind::kFile);
  EXPECT_EQ(parse_source("cam7.mkv").kind, SourceKind::kFile);  // digits among letters
}

TEST(CameraSource, PatternsThatPrintfCannotFillSafelyAreRefused) {
  EXPECT_THROW(parse_source("left_%s.png"), CameraError);
  EXPECT_THROW(parse_source("r%d_%04d.png"), CameraError);
  EXPECT_THROW(parse_source("left_%ld.png"), CameraError);
  EXPECT_THROW(parse_source("left_%"), CameraError);
  EXPECT_THROW(parse_source(""), CameraError);
}

TEST(CameraSource, ADeviceByIndexAndByPathIsTheSameDevice) {
  EXPECT_TRUE(same_device(parse_source("0"), parse_source("/dev/video0")));
  EXPECT_TRUE(same_device(parse_source("/dev/video1"), parse_source("/dev/video1")));
  EXPECT_FALSE(same_device(parse_source("0"), parse_source("1")));
  // Files are never one device: each side reads its own.
  EXPECT_FALSE(same_device(parse_source("a.mp4"), parse_source("a.mp4")));
  EXPECT_FALSE(same_device(parse_source("a_%d.png"), parse_source("a_%d.png")));
}

}  // namespace
}  // namespace shoal::camera
