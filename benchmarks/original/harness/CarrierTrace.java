package origharness;

import java.util.Locale;

import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;

/**
 * Behaviours.carrier's scene traced: every EVERY steps the robot's heading, the resource's position,
 * angle and speed, the robot's velocity relative to the resource along its heading and across it; with
 * a fifth argument "bodies", the heading to 7 digits and both bodies' positions, velocities and spins.
 * usage: CarrierTrace FACING SEED STEPS EVERY [bodies]
 */
public class CarrierTrace {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        String facing = args[0];
        long seed = Long.parseLong(args[1]);
        int steps = Integer.parseInt(args[2]), every = Integer.parseInt(args[3]);
        boolean bodies = args.length > 4 && args[4].equals("bodies");
        double heading = facing.startsWith("east") ? 0 : facing.equals("west") ? Math.PI : Math.PI / 2;
        double off = 0.2 + Calib.R + 0.01;
        Calib.Scene s = new Calib.Scene()
                .robot(Calib.pose(10 - off * Math.cos(heading), 12 - off * Math.sin(heading), heading), 1, 1)
                .resource(0, Calib.pose(10, 12, 0)).start(seed);
        ResourceObject res = s.resources.get(0);
        RobotObject robot = s.robots.get(0);
        res.tryPickup(robot);
        for (int t = 1; t <= steps; t++) {
            s.step(1);
            if (t % every == 0 || res.isCollected()) {
                float a = robot.getBody().getAngle();
                if (bodies) {
                    org.jbox2d.dynamics.Body r = robot.getBody(), b = res.getBody();
                    System.out.printf("%d heading %.6e robot (%.4f, %.4f) v (%.4f, %.4f) w %.4f box (%.4f, %.4f)"
                            + " v (%.4f, %.4f) w %.4f%n", t, a, r.getPosition().x, r.getPosition().y,
                            r.getLinearVelocity().x, r.getLinearVelocity().y, r.getAngularVelocity(),
                            b.getPosition().x, b.getPosition().y, b.getLinearVelocity().x, b.getLinearVelocity().y,
                            b.getAngularVelocity());
                    if (res.isCollected()) break;
                    continue;
                }
                float ux = (float) Math.cos(a), uy = (float) Math.sin(a);
                float dvx = robot.getBody().getLinearVelocity().x - res.getBody().getLinearVelocity().x;
                float dvy = robot.getBody().getLinearVelocity().y - res.getBody().getLinearVelocity().y;
                System.out.printf("%d heading %.4f box (%.3f, %.3f) angle %.4f speed %.3f spin %.3f rel_along %.3f"
                        + " rel_across %.3f%n", t, a, res.getBody().getPosition().x, res.getBody().getPosition().y,
                        res.getBody().getAngle(), res.getBody().getLinearVelocity().length(),
                        res.getBody().getAngularVelocity(), dvx * ux + dvy * uy, -dvx * uy + dvy * ux);
            }
            if (res.isCollected()) break;
        }
    }
}
