#include "voxmatch/ssl/train.hpp"

#include <cmath>
#include <set>

#include "test_util.hpp"
#include "voxmatch/ssl/linear_eval.hpp"

namespace voxmatch::ssl {
namespace {

using test::TempDir;

// 48 synthetic 12 px crops of four classes (a colour and a stripe direction each), in two
// "sessions".
CropSet syntheticCrops() {
  CropSet set;
  set.image_size = 12;
  set.episodes = {"a", "b"};
  set.classes = {"0", "1", "2", "3"};
  set.test_sessions = 1;
  set.images = torch::zeros({48, 3, 12, 12}, torch::kUInt8);
  torch::manual_seed(9);
  for (int i = 0; i < 48; ++i) {
    const int label = i % 4;
    CropItem item;
    item.episode = i < 32 ? 0 : 1;
    item.detection = DetectionId(i);
    item.object = ObjectId(label);
    item.label = label;
    item.train = i < 32;
    set.items.push_back(item);
    torch::Tensor image = torch::randint(0, 60, {3, 12, 12}).to(torch::kUInt8);
    image[label % 3] += 150;
    if (label >= 2) image.slice(2, 0, 12, 3) += 40;  // vertical stripes
    set.images[i] = image;
  }
  return set;
}

TrainOptions tiny(Loss loss) {
  TrainOptions o;
  o.loss = loss;
  o.width = 0.0625;
  o.image_size = 12;
  o.epochs = 2;
  o.batch_size = 8;
  o.learning_rate = 0.2;
  o.threads = 1;
  return o;
}

TEST(Train, TwoEpochsLowerTheLossForEveryObjective) {
  const CropSet crops = syntheticCrops();
  const PositiveLists truth = truthPositives(crops);
  for (const Loss loss : {Loss::kSimClr, Loss::kSimSiam, Loss::kTriplet}) {
    const TrainOptions o = tiny(loss);
    SslNet net = makeNet(o);
    const auto log = train(net, crops, truth, o);
    ASSERT_EQ(log.size(), 2u);
    EXPECT_LT(log[1].loss, log[0].loss) << toString(loss);
  }
}

TEST(Train, SameSeedSameThreadsSameLossCurve) {
  const CropSet crops = syntheticCrops();
  const TrainOptions o = tiny(Loss::kSimClr);
  SslNet a = makeNet(o), b = makeNet(o);
  const auto la = train(a, crops, {}, o), lb = train(b, crops, {}, o);
  for (std::size_t e = 0; e < la.size(); ++e) EXPECT_EQ(la[e].loss, lb[e].loss);
  TrainOptions other = o;
  other.seed = 2;
  SslNet c = makeNet(other);
  EXPECT_NE(train(c, crops, {}, other)[0].loss, la[0].loss);
}

TEST(Train, TheSecondViewIsAListedPositiveOrTheItemItself) {
  const PositiveLists lists = {{2, 3}, {}, {0}, {0}};
  std::set<std::int64_t> seen;
  int own = 0;
  for (int epoch = 0; epoch < 400; ++epoch) {
    const std::int64_t p = drawPartner(lists, 0, 1.0, 7, epoch);
    EXPECT_TRUE(p == 2 || p == 3) << p;
    seen.insert(p);
    EXPECT_EQ(drawPartner(lists, 1, 1.0, 7, epoch), 1);  // no positive: itself
    EXPECT_EQ(drawPartner(lists, 0, 0.0, 7, epoch), 0);  // probability 0: Standard
    own += drawPartner(lists, 0, 0.5, 7, epoch) == 0;
  }
  EXPECT_EQ(seen.size(), 2u);
  EXPECT_GT(own, 150);
  EXPECT_LT(own, 250);
  EXPECT_EQ(drawPartner(lists, 0, 1.0, 7, 3), drawPartner(lists, 0, 1.0, 7, 3));
  EXPECT_EQ(drawPartner({}, 2, 1.0, 7, 3), 2);
}

TEST(Train, AFixedPredictorRateMovesThePredictorFurther) {
  // The cosine schedule averages half the base rate; the fixed predictor keeps all of it, so
  // its weights travel about twice as far from the same start.
  const CropSet crops = syntheticCrops();
  const auto travel = [&](bool fixed) {
    TrainOptions o = tiny(Loss::kSimSiam);
    o.learning_rate = 0.02;
    o.fixed_predictor_rate = fixed;
    SslNet net = makeNet(o);
    std::vector<torch::Tensor> start;
    for (const auto& p : net->predictor->parameters()) start.push_back(p.detach().clone());
    (void)train(net, crops, {}, o);
    double squared = 0.0;
    std::size_t k = 0;
    for (const auto& p : net->predictor->parameters())
      squared += (p.detach() - start[k++]).pow(2).sum().item<double>();
    return std::sqrt(squared);
  };
  const double scheduled = travel(false), fixed = travel(true);
  EXPECT_GT(scheduled, 0.0);
  EXPECT_GT(fixed, 1.4 * scheduled);
}

TEST(Train, OptionsAreValidated) {
  const auto bad = [](auto change) {
    TrainOptions o;
    change(o);
    EXPECT_THROW(o.validate(), OptionError);
  };
  bad([](TrainOptions& o) { o.epochs = 0; });
  bad([](TrainOptions& o) { o.batch_size = 1; });
  bad([](TrainOptions& o) { o.image_size = 4; });
  bad([](TrainOptions& o) { o.learning_rate = -1; });
  bad([](TrainOptions& o) { o.positive_probability = 1.5; });
  bad([](TrainOptions& o) { o.width = 5; });
  bad([](TrainOptions& o) { o.temperature = 0; });
  EXPECT_NO_THROW(TrainOptions{}.validate());
}

TEST(Train, ModelFoldersRoundTripAndRejectOtherArchitectures) {
  TempDir dir;
  const CropSet crops = syntheticCrops();
  TrainOptions o = tiny(Loss::kSimSiam);
  o.epochs = 1;
  SslNet net = makeNet(o);
  const auto log = train(net, crops, {}, o);
  std::filesystem::create_directories(dir / "m");
  writeModel(dir / "m", net, {o, "none", crops.classes, log});
  for (const char* f : {"model.pt", "model.json", "loss.csv", "loss.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "m" / f)) << f;
  }
  auto [back, info] = readModel(dir / "m");
  EXPECT_EQ(info.options.width, o.width);
  EXPECT_EQ(info.positives, "none");
  EXPECT_TRUE(info.options.fixed_predictor_rate);
  EXPECT_EQ(info.log.size(), 1u);
  const torch::Tensor f1 = extractFeatures(net->backbone, crops.images);
  const torch::Tensor f2 = extractFeatures(back->backbone, crops.images);
  EXPECT_TRUE(torch::allclose(f1, f2));
  // model.json claiming another width than the weights hold.
  const std::string json = test::readText(dir / "m" / "model.json");
  test::writeText(dir / "m" / "model.json",
                  test::replaced(json, "\"width\": 0.0625", "\"width\": 0.125"));
  EXPECT_DATA_ERROR((void)readModel(dir / "m"), "model.pt", "not the network model.json describes");
  test::writeText(dir / "m" / "model.json", "{");
  EXPECT_DATA_ERROR((void)readModel(dir / "m"), "model.json", "malformed JSON");
  EXPECT_DATA_ERROR((void)readModel(dir / "none"), "model.json", "not a model folder");
}

}  // namespace
}  // namespace voxmatch::ssl
