package origharness;

import java.util.Locale;

import za.redbridge.simulator.object.RobotObject;

/**
 * Behaviours.wall's scene traced: a robot at (10, 19.5) driving (1, 1) at the north wall 11 degrees off
 * square; each step its heading, position, velocity and spin. usage: WallTrace SEED STEPS
 */
public class WallTrace {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        long seed = Long.parseLong(args[0]);
        int steps = Integer.parseInt(args[1]);
        Calib.Scene s = new Calib.Scene().robot(Calib.pose(10, 19.5, Math.PI / 2 - Math.toRadians(11)), 1, 1)
                .resource(0, Calib.FAR).start(seed);
        RobotObject r = s.robots.get(0);
        for (int t = 1; t <= steps; t++) {
            s.step(1);
            System.out.printf("%d heading %.5f pos (%.4f, %.4f) v (%.3f, %.3f) spin %.3f%n", t, r.getBody().getAngle(),
                    r.getBody().getPosition().x, r.getBody().getPosition().y, r.getBody().getLinearVelocity().x,
                    r.getBody().getLinearVelocity().y, r.getBody().getAngularVelocity());
        }
    }
}
