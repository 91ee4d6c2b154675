package origharness;

import java.util.Locale;

import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;

/**
 * One robot pushing a resource north, unattached (pickup off), fixed order (Mechanism's stepper): the
 * resource's and the robot's velocity along y after each physics step and each body's ground-friction
 * state at its end, to compare the momentum flow of a push with neatm's.
 * usage: PushTrace SIZE STEPS [SEED]   prints step, box vy, robot vy, the gap between the centres, friction
 * states, whether the robot stepped before the physics; with SEED, MASON's shuffled order drawn from java.util.Random(SEED) as Mechanism's stepper does
 */
public class PushTrace {
    /** Where the physics step (the stepper's last entry before shuffling) lies in this step's order. */
    static int physicsIndex(java.util.List<sim.engine.Steppable> now, Mechanism.Stepper st) {
        return now.indexOf(st.order.get(st.order.size() - 1));
    }

    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        int size = Integer.parseInt(args[0]);
        int steps = Integer.parseInt(args[1]);
        float half = Calib.SIDE[size] / 2;
        Calib.Scene s = new Calib.Scene();
        s.robot(Calib.pose(10, 12 - half - 0.152, Math.PI / 2), 1, 1);
        s.resource(size, Calib.pose(10, 12, 0)).start(1);
        s.resources.get(0).setCollected(true);  // pickup off, as Calib's push
        ResourceObject res = s.resources.get(0);
        RobotObject robot = s.robots.get(0);
        Mechanism.Stepper st = args.length > 2 ? new Mechanism.Stepper(s, Long.parseLong(args[2]), true)
                : new Mechanism.Stepper(s, 1, false);
        for (int t = 0; t < steps; t++) {
            // Mechanism.Stepper.step(1), noting whether the robot stepped before the physics
            java.util.List<sim.engine.Steppable> now = new java.util.ArrayList<>(st.order);
            if (st.shuffled) java.util.Collections.shuffle(now, st.random);
            boolean before = now.indexOf(robot) < now.size() - 1 && now.indexOf(robot) < physicsIndex(now, st);
            for (sim.engine.Steppable o : now) o.step(st.sim);
            float vb = res.getBody().getLinearVelocity().y, vr = robot.getBody().getLinearVelocity().y;
            float gap = res.getBody().getPosition().y - robot.getBody().getPosition().y;
            System.out.printf("%d %.4f %.4f gap %.4f friction box %s robot %s robot-before-physics %b%n", t, vb,
                    vr, gap, WeldTrace.frictionType(res.getBody()), WeldTrace.frictionType(robot.getBody()), before);
        }
    }
}
