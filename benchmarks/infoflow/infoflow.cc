// infoflow: OpenCV's information-flow matting (Aksoy et al. 2017) on one image.
//
//   infoflow IMAGE TRIMAP ALPHA
//
// IMAGE is an 8-bit colour image, TRIMAP an 8-bit grey trimap (OpenCV's
// infoFlow treats <= 51 as background, >= 204 as foreground, the rest as
// unknown), ALPHA the 8-bit grey matte written.  On success the last line of
// standard output is "infoflow_seconds S": the wall time of the infoFlow call
// alone, without reading or writing files.  Exit code 2 on bad arguments or
// unreadable inputs, 1 if OpenCV fails.
#include <chrono>
#include <iostream>

// OpenCV 4.6's alphamat.hpp does not include core.hpp itself: core comes first.
#include <opencv2/core.hpp>
#include <opencv2/alphamat.hpp>
#include <opencv2/imgcodecs.hpp>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: infoflow IMAGE TRIMAP ALPHA\n";
    return 2;
  }
  const cv::Mat image = cv::imread(argv[1], cv::IMREAD_COLOR);
  cv::Mat trimap = cv::imread(argv[2], cv::IMREAD_GRAYSCALE);
  if (image.empty() || trimap.empty()) {
    std::cerr << "infoflow: cannot read " << (image.empty() ? argv[1] : argv[2]) << "\n";
    return 2;
  }
  if (image.size() != trimap.size()) {
    std::cerr << "infoflow: image is " << image.cols << "x" << image.rows << ", trimap is "
              << trimap.cols << "x" << trimap.rows << "\n";
    return 2;
  }

  cv::Mat alpha;
  double seconds = 0.0;
  try {
    const auto start = std::chrono::steady_clock::now();
    cv::alphamat::infoFlow(image, trimap, alpha);  // note: rewrites trimap in place
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } catch (const cv::Exception& error) {
    std::cerr << "infoflow: OpenCV failed: " << error.what() << "\n";
    return 1;
  }
  if (!cv::imwrite(argv[3], alpha)) {
    std::cerr << "infoflow: cannot write " << argv[3] << "\n";
    return 1;
  }
  std::cout << "infoflow_seconds " << seconds << std::endl;
  return 0;
}
