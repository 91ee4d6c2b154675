package origharness;

import java.util.Locale;

import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;

/**
 * CarrierTrace's scene, every EVERY steps: the robot's heading (to 7 digits) and both bodies' positions,
 * velocities and spins (issue 19, h19).
 * usage: CarrierSteps FACING SEED STEPS EVERY
 */
public class CarrierSteps {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        String facing = args[0];
        long seed = Long.parseLong(args[1]);
        int steps = Integer.parseInt(args[2]), every = Integer.parseInt(args[3]);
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
                float ux = (float) Math.cos(a), uy = (float) Math.sin(a);
                float dvx = robot.getBody().getLinearVelocity().x - res.getBody().getLinearVelocity().x;
                float dvy = robot.getBody().getLinearVelocity().y - res.getBody().getLinearVelocity().y;
                System.out.printf("%d heading %.6e robot (%.4f, %.4f) v (%.4f, %.4f) w %.4f box (%.4f, %.4f) v (%.4f, %.4f) w %.4f%n", t, a, robot.getBody().getPosition().x, robot.getBody().getPosition().y, robot.getBody().getLinearVelocity().x, robot.getBody().getLinearVelocity().y, robot.getBody().getAngularVelocity(), res.getBody().getPosition().x, res.getBody().getPosition().y, res.getBody().getLinearVelocity().x, res.getBody().getLinearVelocity().y, res.getBody().getAngularVelocity()); 
            }
            if (res.isCollected()) break;
        }
    }
}
