package origharness;

import java.util.Locale;

import org.jbox2d.common.Vec2;
import org.jbox2d.dynamics.Fixture;

import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;

/**
 * A welded carrier's and its resource's velocity after each physics step (fixed order, Mechanism's
 * stepper): whether the pair leaves the solver moving together (a rigid weld) or apart (the contact,
 * which still acts between welded bodies, left the robot slower than the box).
 * usage: WeldTrace SIZE ROBOT_RESTITUTION STEPS   prints step, box vy, robot vy, robot vy - box vy, the
 * centres' distance and each body's ground-friction state at the end of the step
 */
public class WeldTrace {
    /** The state a body's TopDownFrictionJoint ended the last step's velocity iterations in. */
    static String frictionType(org.jbox2d.dynamics.Body body) {
        for (org.jbox2d.dynamics.joints.Joint j = body.getWorld().getJointList(); j != null; j = j.getNext()) {
            if (j instanceof org.jbox2d.dynamics.joints.TopDownFrictionJoint && j.getBodyA() == body) {
                return String.valueOf(Mechanism.field(j, org.jbox2d.dynamics.joints.TopDownFrictionJoint.class,
                        "frictionType"));
            }
        }
        return "none";
    }

    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        int size = Integer.parseInt(args[0]);
        float e = Float.parseFloat(args[1]);
        int steps = Integer.parseInt(args[2]);
        float half = Calib.SIDE[size] / 2;
        Calib.Scene s = new Calib.Scene();
        s.robot(Calib.pose(10, 12 + half + 0.16, -Math.PI / 2), 1, 1);
        s.resource(size, Calib.pose(10, 12, 0)).start(1);
        ResourceObject res = s.resources.get(0);
        RobotObject robot = s.robots.get(0);
        for (Fixture f = robot.getBody().getFixtureList(); f != null; f = f.getNext()) f.setRestitution(e);
        ResourceObject.AnchorPoint anchor = res.getClosestAnchorPoint(robot.getBody().getPosition());
        Vec2 w = res.getBody().getWorldPoint(anchor.getPosition());
        robot.getBody().setTransform(new Vec2(w.x, w.y + Calib.R + 0.01f), (float) (-Math.PI / 2));
        res.tryPickup(robot);
        Mechanism.Stepper st = new Mechanism.Stepper(s, 1, false);
        for (int t = 0; t < steps; t++) {
            st.step(1);
            float vb = res.getBody().getLinearVelocity().y, vr = robot.getBody().getLinearVelocity().y;
            float gap = robot.getBody().getPosition().y - res.getBody().getPosition().y;
            System.out.printf("%d %.4f %.4f %.4f gap %.4f friction box %s robot %s%n", t, vb, vr, vr - vb, gap,
                    frictionType(res.getBody()), frictionType(robot.getBody()));
        }
    }
}
