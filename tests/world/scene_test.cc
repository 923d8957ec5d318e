#include "world/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "tactex/common/error.h"
#include "testing/expect_throws_message.h"
#include "testing/test_objects.h"

namespace tactex::world {
namespace {

std::string HandXml() {
  std::ifstream in(std::filesystem::path(TACTEX_DATA_DIR) / "hands" / "bh280.xml");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(SceneTest, ObjectGetsOneGeomPerConvexPartAndItsMass) {
  model::ObjectModel object =
      testing::BoxObject("two_boxes", Eigen::Vector3d(0.05, 0.02, 0.03), 0.6);
  geometry::TriangleMesh second = testing::BoxMesh(Eigen::Vector3d(0.02, 0.02, 0.06));
  object.convex_parts.push_back(second);
  const MjModelPtr model =
      CompileXml(BuildSceneXml(HandXml(), object, {0.1, -0.05, 0.3}), "test scene");
  const int body = mj_name2id(model.get(), mjOBJ_BODY, kObjectBody);
  ASSERT_GE(body, 0);
  int geoms = 0;
  for (int g = 0; g < model->ngeom; ++g) geoms += model->geom_bodyid[g] == body;
  EXPECT_EQ(geoms, 2);
  EXPECT_NEAR(model->body_mass[body], 0.6, 1e-9);
  EXPECT_NEAR(model->body_pos[3 * body], 0.1, 1e-9);
  EXPECT_NEAR(model->body_pos[3 * body + 1], -0.05, 1e-9);
  EXPECT_GE(mj_name2id(model.get(), mjOBJ_GEOM, kTableGeom), 0);
}

// The geoms of the object's body in `model`.
std::vector<int> ObjectGeoms(const mjModel& model) {
  const int body = mj_name2id(&model, mjOBJ_BODY, kObjectBody);
  std::vector<int> geoms;
  for (int g = 0; g < model.ngeom; ++g) {
    if (model.geom_bodyid[g] == body) geoms.push_back(g);
  }
  return geoms;
}

model::ObjectModel TwoPartBox(double friction, double table_friction) {
  model::ObjectModel object =
      testing::BoxObject("two_boxes", Eigen::Vector3d(0.05, 0.02, 0.03), 0.6);
  object.convex_parts.push_back(testing::BoxMesh(Eigen::Vector3d(0.02, 0.02, 0.06)));
  object.friction = friction;
  object.table_friction = table_friction;
  return object;
}

TEST(SceneTest, TheObjectsFrictionRulesTheHandAndAPairPerPartRulesTheTable) {
  const MjModelPtr model = CompileXml(
      BuildSceneXml(HandXml(), TwoPartBox(0.3, 0.7), {0.0, 0.0, 0.0}), "test scene");
  const std::vector<int> parts = ObjectGeoms(*model);
  ASSERT_EQ(parts.size(), 2u);
  const int table = mj_name2id(model.get(), mjOBJ_GEOM, kTableGeom);
  const int hand = mj_name2id(model.get(), mjOBJ_BODY, "hand_base");
  for (int g = 0; g < model->ngeom; ++g) {
    const bool on_hand = model->body_rootid[model->geom_bodyid[g]] == hand;
    if (!on_hand) continue;
    // Every hand geom yields to the object's, and its friction outweighs the table's.
    EXPECT_LT(model->geom_priority[g], kObjectGeomPriority) << g;
    EXPECT_EQ(model->geom_priority[g], model->geom_priority[table]) << g;
    EXPECT_GT(model->geom_friction[3 * g], model->geom_friction[3 * table]) << g;
  }
  // The hand–object contacts keep the softness MuJoCo's mixing gave them when every geom
  // had one priority: the mean of the hand's solref and solimp and MuJoCo's defaults.
  const int palm_pad = mj_name2id(model.get(), mjOBJ_GEOM, "palm_pad_geom");
  ASSERT_GE(palm_pad, 0);
  mjtNum default_solref[mjNREF];
  mjtNum default_solimp[mjNIMP];
  mj_defaultSolRefImp(default_solref, default_solimp);
  for (int g : parts) {
    EXPECT_EQ(model->geom_priority[g], kObjectGeomPriority);
    EXPECT_NEAR(model->geom_friction[3 * g], 0.3, 1e-12);
    for (int i = 0; i < mjNREF; ++i) {
      EXPECT_NEAR(model->geom_solref[mjNREF * g + i],
                  0.5 * (model->geom_solref[mjNREF * palm_pad + i] + default_solref[i]), 1e-12);
    }
    for (int i = 0; i < mjNIMP; ++i) {
      EXPECT_NEAR(model->geom_solimp[mjNIMP * g + i],
                  0.5 * (model->geom_solimp[mjNIMP * palm_pad + i] + default_solimp[i]), 1e-12);
    }
  }
  ASSERT_EQ(model->npair, 2);
  for (int p = 0; p < model->npair; ++p) {
    EXPECT_EQ(model->pair_geom1[p], table);
    EXPECT_EQ(model->pair_geom2[p], parts[p]);
    EXPECT_NEAR(model->pair_friction[5 * p], 0.7, 1e-12);
    EXPECT_NEAR(model->pair_friction[5 * p + 1], 0.7, 1e-12);
    // MuJoCo's default softness, as two geoms of default solref and solimp had.
    EXPECT_NEAR(model->pair_solref[mjNREF * p], 0.02, 1e-12);
    EXPECT_NEAR(model->pair_solimp[mjNIMP * p], 0.9, 1e-12);
  }
}

TEST(SceneTest, TheObjectRestsOnTheTableThroughItsPairsAloneWithTheTableFriction) {
  // Away from the hand, which the bare scene holds at the origin.
  const MjModelPtr model = CompileXml(
      BuildSceneXml(HandXml(), TwoPartBox(0.3, 0.7), {0.4, -0.4, 0.0}), "test scene");
  const MjDataPtr data(mj_makeData(model.get()));
  for (int step = 0; step < 200; ++step) mj_step(model.get(), data.get());
  const int table = mj_name2id(model.get(), mjOBJ_GEOM, kTableGeom);
  const std::vector<int> parts = ObjectGeoms(*model);
  int on_table = 0;
  for (int c = 0; c < data->ncon; ++c) {
    const mjContact& contact = data->contact[c];
    const bool object = std::count(parts.begin(), parts.end(), contact.geom1) > 0 ||
                        std::count(parts.begin(), parts.end(), contact.geom2) > 0;
    if (!object || (contact.geom1 != table && contact.geom2 != table)) continue;
    ++on_table;
    // A dynamic contact as well as the pair's would carry the object's 0.3.
    EXPECT_NEAR(contact.friction[0], 0.7, 1e-12) << "contact " << c;
  }
  EXPECT_GE(on_table, 3) << "the box should rest on a patch of contacts";
  const int body = mj_name2id(model.get(), mjOBJ_BODY, kObjectBody);
  EXPECT_NEAR(data->xpos[3 * body + 2], 0.0, 0.002) << "the box sank into the table";
}

TEST(SceneTest, WorldOptionsScaleTheScenesObjectPhysicsAndNotTheObjectModel) {
  const model::ObjectModel object = TwoPartBox(0.5, 0.4);
  MujocoWorldOptions options;
  options.object_friction_scale = 0.5;
  options.object_mass_scale = 2.0;
  options.table_friction_scale = 1.5;
  const MjModelPtr model =
      CompileXml(BuildSceneXml(HandXml(), object, {0.0, 0.0, 0.0}, options), "test scene");
  const int body = mj_name2id(model.get(), mjOBJ_BODY, kObjectBody);
  EXPECT_NEAR(model->body_mass[body], 1.2, 1e-9);
  for (int g : ObjectGeoms(*model)) EXPECT_NEAR(model->geom_friction[3 * g], 0.25, 1e-12);
  for (int p = 0; p < model->npair; ++p) EXPECT_NEAR(model->pair_friction[5 * p], 0.6, 1e-12);
  // The object model, which the estimator uses, keeps its nominal physics.
  EXPECT_EQ(object.mass_kg, 0.6);
  EXPECT_EQ(object.friction, 0.5);
  EXPECT_EQ(object.table_friction, 0.4);
}

// An object of `parts` box parts in a row along x: more parts than std::sort keeps in order
// (16) gives the MJCF's table pairs, of one signature, an order of the compiler's own.
model::ObjectModel RowOfBoxes(int parts) {
  model::ObjectModel object = testing::BoxObject("row", Eigen::Vector3d(0.004, 0.03, 0.03), 0.6);
  for (int i = 1; i < parts; ++i) {
    geometry::TriangleMesh part = testing::BoxMesh(Eigen::Vector3d(0.004, 0.03, 0.03));
    for (Eigen::Vector3d& v : part.vertices) v.x() += 0.008 * i;
    object.convex_parts.push_back(part);
  }
  return object;
}

// Whether two steps' contacts are the same, bit for bit and in the same order.
void ExpectSameContacts(const mjData& a, const mjData& b, int step) {
  ASSERT_EQ(a.ncon, b.ncon) << "step " << step;
  for (int c = 0; c < a.ncon; ++c) {
    const mjContact& x = a.contact[c];
    const mjContact& y = b.contact[c];
    ASSERT_EQ(x.geom1, y.geom1) << "step " << step << ", contact " << c;
    ASSERT_EQ(x.geom2, y.geom2) << "step " << step << ", contact " << c;
    EXPECT_EQ(x.dim, y.dim);
    EXPECT_EQ(x.dist, y.dist);
    EXPECT_EQ(x.includemargin, y.includemargin);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(x.pos[i], y.pos[i]);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(x.friction[i], y.friction[i]);
    for (int i = 0; i < mjNREF; ++i) EXPECT_EQ(x.solref[i], y.solref[i]);
    for (int i = 0; i < mjNIMP; ++i) EXPECT_EQ(x.solimp[i], y.solimp[i]);
  }
}

TEST(SceneTest, ExplicitPairsAndTheirCullingSimulateBitForBitAsMujocosDynamicCollisions) {
  const std::string xml = BuildSceneXml(HandXml(), RowOfBoxes(20), {-0.08, 0.0, 0.2});
  const MjModelPtr dynamic = CompileXml(xml, "test scene");
  const MjModelPtr paired = CompileXmlWithExplicitPairs(xml, "test scene");
  const MjModelPtr culled = CompileXmlWithExplicitPairs(xml, "test scene");
  EXPECT_EQ(dynamic->opt.collision, mjCOL_ALL);
  ASSERT_EQ(paired->opt.collision, mjCOL_PAIR);
  EXPECT_GT(paired->npair, dynamic->npair);
  SceneStepper stepper(culled.get());
  ASSERT_TRUE(stepper.culling());
  const MjDataPtr a(mj_makeData(dynamic.get()));
  const MjDataPtr b(mj_makeData(paired.get()));
  const MjDataPtr c(mj_makeData(culled.get()));
  // The hand, palm down and fingers spread, dropped from 30 cm onto the row and the table.
  const int hand = mj_name2id(dynamic.get(), mjOBJ_JOINT, kHandJoint);
  const int spread = mj_name2id(dynamic.get(), mjOBJ_ACTUATOR, "spread_act");
  for (mjData* d : {a.get(), b.get(), c.get()}) {
    mjtNum* qpos = d->qpos + dynamic->jnt_qposadr[hand];
    qpos[2] = 0.3;
    qpos[3] = 0.0;
    qpos[4] = 1.0;
    d->ctrl[spread] = 1.0;
  }
  const int hand_body = dynamic->jnt_bodyid[hand];
  const std::vector<int> parts = ObjectGeoms(*dynamic);
  int hand_object = 0, hand_table = 0, fewest_pairs = paired->npair;
  for (int step = 0; step < 600; ++step) {
    mj_step(dynamic.get(), a.get());
    mj_step(paired.get(), b.get());
    stepper.Step(c.get());
    fewest_pairs = std::min(fewest_pairs, culled->npair);
    ExpectSameContacts(*a, *b, step);
    ExpectSameContacts(*a, *c, step);
    if (HasFatalFailure()) return;
    for (int k = 0; k < a->ncon; ++k) {
      const mjContact& x = a->contact[k];
      const bool on_hand = dynamic->body_rootid[dynamic->geom_bodyid[x.geom2]] == hand_body;
      const bool on_object = std::count(parts.begin(), parts.end(), x.geom2) > 0;
      hand_table += on_hand && dynamic->geom_bodyid[x.geom1] == 0;
      hand_object += on_object && dynamic->body_rootid[dynamic->geom_bodyid[x.geom1]] == hand_body;
    }
    for (int i = 0; i < dynamic->nq; ++i) {
      ASSERT_EQ(a->qpos[i], b->qpos[i]) << "step " << step;
      ASSERT_EQ(a->qpos[i], c->qpos[i]) << "step " << step;
    }
    for (int i = 0; i < dynamic->nv; ++i) {
      ASSERT_EQ(a->qvel[i], b->qvel[i]) << "step " << step;
      ASSERT_EQ(a->qvel[i], c->qvel[i]) << "step " << step;
    }
  }
  // The test means something only if the hand met both, and pairs were culled.
  EXPECT_GT(hand_object, 0);
  EXPECT_GT(hand_table, 0);
  EXPECT_LT(fewest_pairs, paired->npair / 2);
}

TEST(SceneTest, BrokenXmlGivesAnErrorWithMujocosMessage) {
  EXPECT_THROWS_MESSAGE(CompileXml("<mujoco><worldbody><body></mujoco>", "broken scene"), Error,
                        testing::StartsWith("broken scene: MuJoCo could not compile the scene: "),
                        testing::OneLine());
}

}  // namespace
}  // namespace tactex::world
